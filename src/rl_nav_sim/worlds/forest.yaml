# A forest of thin poles: 60 of 5-15 cm radius in an 8 x 8 m room, every gap at least
# 0.54 m (1.5 times the robot's width); new layout per seed.
name: forest
procedural:
  generator: forest
  size: [8.0, 8.0]
  count: 60
  min_gap: 0.54
