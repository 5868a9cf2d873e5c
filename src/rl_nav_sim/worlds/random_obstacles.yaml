# The default training world: 30 random boxes and cylinders in an 8 m x 8 m room,
# a different layout for every episode seed.
name: random_obstacles
procedural:
  generator: random_obstacles
  size: [8.0, 8.0]
  count: 30
  min_size: 0.2
  max_size: 0.6
  circle_fraction: 0.4
  margin: 0.6
