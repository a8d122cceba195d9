# Paper Fig. 1 (top): adjust footholds, pick up a box, climb stairs carrying it, cross a gap.
name: stairs_box
robot: g1
terrain:
  resolution: 0.02
  size: [7.0, 3.0]
  origin: [-1.0, -1.5]
  features:
    - {type: stairs, start: [1.8, 0.0], yaw: 0.0, width: 1.4, steps: 3, tread: 0.30, riser: 0.12}
    - {type: box, center: [3.0, 0.0], size: [0.6, 1.4], height: 0.36, yaw: 0.0}   # landing after the third tread
    - {type: gap, center: [3.45, 0.0], length: 0.30, width: 3.0, yaw: 0.0, floor: -0.6}
    - {type: box, center: [4.2, 0.0], size: [1.2, 1.4], height: 0.36, yaw: 0.0}   # far platform
    - {type: box, center: [0.9, 0.85], size: [0.4, 0.4], height: 0.40, yaw: 0.0}  # table beside the path
objects:
  - {name: box, size: [0.30, 0.30, 0.25], mass: 1.5, pose: [0.9, 0.85, 0.525, 0.0]}   # on the table
start: [0.0, 0.0, 0.0]
tasks:
  - {type: walk, to: [0.5, 0.2, 1.0], speed: 0.3}
  - {type: reach, object: box, grasp: both, posture: {height: 0.68, pitch: 0.15}}
  - {type: carry, object: box}
  - {type: footsteps, goal: [4.3, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
