# A large office floor for following a global plan: two floors of seven 3 m rooms on each
# side of a 1.5 m corridor (21 x 15 m), joined by doors between back-to-back rooms; new
# layout per seed (benchmarks/plan_following.py, docs/DEPLOY.md).
name: office_large
procedural:
  generator: office
  cols: 7
  bands: 2
  room_size: 3.0
  corridor_width: 1.5
  door_width: 0.9
  side_door_fraction: 0.5
  furniture: 2
