# Three 0.12 m stairs up (0.30 m treads), a 0.6 m platform, three 0.12 m stairs down, flat ground after:
# stair descent step after step (the expert's variable-height DCM and step-down rules).
name: stairs_up_down
robot: g1
terrain:
  resolution: 0.02
  size: [6.0, 3.0]
  origin: [-1.0, -1.5]
  features:
    - {type: stairs, start: [0.8, 0.0], yaw: 0.0, width: 1.4, steps: 3, tread: 0.30, riser: 0.12}   # up: x 0.8-1.7, tops 0.12 / 0.24 / 0.36
    - {type: box, center: [2.0, 0.0], size: [0.6, 1.4], height: 0.36, yaw: 0.0}   # the platform, x 1.7-2.3
    - {type: stairs, start: [3.2, 0.0], yaw: 3.141592653589793, width: 1.4, steps: 3, tread: 0.30, riser: 0.12}   # down: x 2.3-3.2, tops 0.36 / 0.24 / 0.12
start: [0.0, 0.0, 0.0]
tasks:
  - {type: footsteps, goal: [3.8, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
