# A crowd: 8 discs of 15-30 cm radius at 0.1-0.5 m/s, some back and forth, some wandering,
# some crossing the room through its centre, among 4 static obstacles; new per seed.
name: crowd
procedural:
  generator: crowd
  size: [8.0, 8.0]
  count: 8
  min_speed: 0.1
  max_speed: 0.5
