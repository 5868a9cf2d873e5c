# Training across families: each seed draws one family by these weights and gets that
# family's world of that seed (held-out seeds are held out in every family).
name: mixed
mix:
  random_obstacles: 2
  maze: 1
  moving_obstacles: 1
  office: 1
  forest: 1
  crowd: 1
