# An 8 m x 8 m room with nothing in it.
name: empty_room
size: [8.0, 8.0]
