# Velocity tracking on flat ground: 5 m at 0.4 m/s, a 90° turn, stop and stand.
name: flat_walk
robot: g1
terrain:
  resolution: 0.02
  size: [8.0, 5.0]
  origin: [-1.0, -2.0]
  features: []
start: [0.0, 0.0, 0.0]
tasks:
  - {type: stand, duration: 0.5}
  - {type: walk, to: [5.0, 0.0, 0.0], speed: 0.4}
  - {type: walk, to: [5.0, 1.0, 1.5708], speed: 0.4}
  - {type: stand, duration: 2.0}
