# Posture tracking (the paper's Table I posture columns): stand through pelvis-height, torso-pitch,
# roll and torso-yaw commands, then step over flat ground twice with a posture held, and stand.
name: posture
robot: g1
terrain:
  resolution: 0.02
  size: [6.0, 4.0]
  origin: [-1.0, -2.0]
  features: []
start: [0.0, 0.0, 0.0]
tasks:
  - {type: stand, duration: 0.5}
  - {type: stand, duration: 2.0, posture: {height: 0.69}}
  - {type: stand, duration: 2.0, posture: {height: 0.72, pitch: 0.3}}
  - {type: stand, duration: 2.0, posture: {roll: 0.1}}
  - {type: stand, duration: 2.0, posture: {yaw: 0.5}}
  - {type: stand, duration: 2.0, posture: {yaw: -0.5, pitch: 0.15}}
  - {type: footsteps, goal: [1.5, 0.0, 0.0], posture: {height: 0.71, pitch: 0.15}}
  - {type: footsteps, goal: [3.0, 0.0, 0.0], posture: {yaw: 0.3}}
  - {type: stand, duration: 1.0}
