# Paper Fig. 1 (bottom): stepping stones while the arms make large swings and the torso leans,
# mimicking bullet-dodging motions (a procedural hand-pose clip with posture commands).
name: bullet_dodge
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
        - [0.85, 0.15, 0.05]
        - [1.15, -0.15, 0.10]
        - [1.45, 0.15, 0.06]
        - [1.75, -0.15, 0.12]
        - [2.05, 0.15, 0.08]
        - [2.35, -0.15, 0.04]
        - [2.65, 0.15, 0.07]
        - [2.95, -0.15, 0.03]
start: [0.0, 0.0, 0.0]
tasks:
  - {type: clip, clip: {procedural: bullet_dodge, duration: 3.0}}
  - {type: footsteps, goal: [3.6, 0.0, 0.0], clip: {procedural: bullet_dodge}}
  - {type: stand, duration: 1.0}
