# A fixed hand-made world: shelves (boxes), pillars (circles), a ramp-shaped polygon,
# a partition wall with a door, and a forklift (moving) on an aisle.
name: warehouse
size: [10.0, 8.0]
wall_thickness: 0.15
obstacles:
  - {type: box, center: [2.5, 2.0], size: [3.0, 0.6]}
  - {type: box, center: [2.5, 6.0], size: [3.0, 0.6]}
  - {type: box, center: [7.5, 2.0], size: [0.6, 2.0], angle: 0.3}
  - {type: circle, center: [5.0, 4.0], radius: 0.3}
  - {type: circle, center: [8.5, 6.5], radius: 0.25}
  - {type: polygon, points: [[6.0, 5.5], [7.2, 5.5], [6.6, 6.6]]}
  - {type: wall, start: [5.0, 0.0], end: [5.0, 2.5], thickness: 0.1}
moving:
  - {radius: 0.3, speed: 0.4, waypoints: [[1.0, 4.0], [4.0, 4.0]]}
