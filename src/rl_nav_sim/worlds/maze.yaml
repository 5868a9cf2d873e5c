# Corridors: a 4 x 4 maze of 2 m cells with a few loops, new layout per seed.
name: maze
procedural:
  generator: maze
  rows: 4
  cols: 4
  cell_size: 2.0
  wall_thickness: 0.1
  extra_openings: 2
