# Foothold tracking up a steady 10° incline (admitted by C2, rejected by C1).
name: slope
robot: g1
terrain:
  resolution: 0.02
  size: [5.0, 3.0]
  origin: [-1.0, -1.5]
  features:
    - {type: slope, start: [0.8, 0.0], length: 2.4, width: 1.6, angle_deg: 10, yaw: 0.0}
start: [0.0, 0.0, 0.0]
tasks:
  - {type: footsteps, goal: [2.6, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
