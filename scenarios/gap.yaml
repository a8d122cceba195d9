# Foothold tracking across a 0.20 m gap (the step model's elliptical reach crosses about 0.22 m: 0.40 m forward less the 0.18 m sole).
name: gap
robot: g1
terrain:
  resolution: 0.02
  size: [4.0, 3.0]
  origin: [-1.0, -1.5]
  features:
    - {type: gap, center: [1.2, 0.0], length: 0.20, width: 3.0, yaw: 0.0, floor: -1.0}
start: [0.0, 0.0, 0.0]
tasks:
  - {type: footsteps, goal: [2.2, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
