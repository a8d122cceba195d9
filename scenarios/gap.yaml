# Foothold tracking across a 0.14 m gap in one straight step. The sole (0.18 m), the edge band and the
# 0.40 m reach leave about 0.14 m; wider gaps are crossed only with feet yawed 0.6-0.8 rad (planned, but hard to walk).
name: gap
robot: g1
terrain:
  resolution: 0.02
  size: [4.0, 3.0]
  origin: [-1.0, -1.5]
  features:
    - {type: gap, center: [1.2, 0.0], length: 0.14, width: 3.0, yaw: 0.0, floor: -1.0}
start: [0.0, 0.0, 0.0]
tasks:
  - {type: footsteps, goal: [2.2, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
