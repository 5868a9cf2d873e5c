# A large maze for following a global plan: 6 x 6 cells of 2 m (12 x 12 m) with a few
# loops, new layout per seed (benchmarks/plan_following.py, docs/DEPLOY.md).
name: maze_large
procedural:
  generator: maze
  rows: 6
  cols: 6
  cell_size: 2.0
  wall_thickness: 0.1
  extra_openings: 3
