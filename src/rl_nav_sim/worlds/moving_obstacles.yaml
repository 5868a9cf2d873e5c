# 10 static obstacles and 4 cylinders crossing the room at 0.3 m/s, new layout per seed.
name: moving_obstacles
procedural:
  generator: moving_obstacles
  size: [8.0, 8.0]
  count: 10
  moving_count: 4
  moving_radius: 0.25
  moving_speed: 0.3
