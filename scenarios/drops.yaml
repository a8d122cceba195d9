# Three consecutive 0.15 m drops: from a 0.45 m platform down 0.30 / 0.15 m ledges (0.6 m deep) to the ground.
name: drops
robot: g1
terrain:
  resolution: 0.02
  size: [5.0, 3.0]
  origin: [-1.0, -1.5]
  features:
    - {type: box, center: [-0.3, 0.0], size: [1.4, 1.4], height: 0.45, yaw: 0.0}   # start platform, x -1.0-0.4
    - {type: box, center: [0.7, 0.0], size: [0.6, 1.4], height: 0.30, yaw: 0.0}   # x 0.4-1.0
    - {type: box, center: [1.3, 0.0], size: [0.6, 1.4], height: 0.15, yaw: 0.0}   # x 1.0-1.6
start: [0.0, 0.0, 0.0]
tasks:
  - {type: footsteps, goal: [2.4, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
