# Foothold tracking over seeded rough ground (locally level patches admitted by C1).
name: rough
robot: g1
terrain:
  resolution: 0.02
  size: [5.5, 3.0]
  origin: [-1.0, -1.5]
  features:
    - {type: rough, min: [0.6, -1.2], max: [3.6, 1.2], amplitude: 0.03, seed: 3, cell: 0.15}
start: [0.0, 0.0, 0.0]
tasks:
  - {type: footsteps, goal: [4.0, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
