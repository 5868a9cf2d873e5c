# An office floor: three rooms on each side of a 1.5 m corridor, a door from every room
# onto it and some between neighbours, desks and cabinets inside; new layout per seed.
name: office
procedural:
  generator: office
  cols: 3
  room_size: 3.0
  corridor_width: 1.5
  door_width: 0.9
  side_door_fraction: 0.5
  furniture: 2
