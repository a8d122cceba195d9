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
    - {type: gap, center: [3.37, 0.0], length: 0.14, width: 3.0, yaw: 0.0, floor: -0.6}   # crossed in one straight step (see gap.yaml)
    - {type: box, center: [4.12, 0.0], size: [1.36, 1.4], height: 0.36, yaw: 0.0}   # far platform
    # table beside the path: 0.55 m, a workbench at G1's scale (1.3 m tall); a lower one made the
    # reach squat so deep that the knee bent into the table's side (the map has no knee room under it)
    - {type: box, center: [0.9, 0.85], size: [0.4, 0.4], height: 0.55, yaw: 0.0}
objects:
  - {name: box, size: [0.30, 0.30, 0.25], mass: 1.5, pose: [0.9, 0.81, 0.675, 0.0]}   # on the table, 1 cm from its front edge
start: [0.0, 0.0, 0.0]
tasks:
  - {type: walk, to: [0.5, 0.2, 1.0], speed: 0.3}
  - {type: reach, object: box, grasp: both, posture: {height: 0.72, pitch: 0.35}}   # lean more than squat: the knees stay off the table
  - {type: carry, object: box}
  - {type: walk, to: [0.75, 0.05, 0.0], speed: 0.2}   # back away from the table, turning to face the stairs
  - {type: footsteps, goal: [4.3, 0.0, 0.0]}
  - {type: stand, duration: 1.0}
