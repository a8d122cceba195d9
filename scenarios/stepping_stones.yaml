# Paper Fig. 1 (bottom) without the arm swings: cylindrical stones of varied height over a pit.
# Stones alternate left/right so each foot has its own lane.
name: stepping_stones
robot: g1
terrain:
  resolution: 0.02
  size: [5.5, 3.0]
  origin: [-1.0, -1.5]
  features:
    - {type: gap, center: [1.9, 0.0], length: 2.6, width: 3.0, yaw: 0.0, floor: -0.5}
    - type: stones
      radius: 0.20
      centers:
        - [0.85, 0.15, 0.04]
        - [1.15, -0.15, 0.08]
        - [1.45, 0.15, 0.12]
        - [1.75, -0.15, 0.10]
        - [2.05, 0.15, 0.06]
        - [2.35, -0.15, 0.09]
        - [2.65, 0.15, 0.05]
        - [2.95, -0.15, 0.02]
start: [0.0, 0.0, 0.0]
tasks:
  - {type: stand, duration: 0.5}
  - {type: footsteps, goal: [3.6, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
