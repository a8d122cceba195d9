# Explicit-footholds stairs test (issue 6): a flat approach, 3 steps of 0.12 m riser / 0.30 m tread,
# a landing; step-to gait (the leading foot onto a tread centre, the trailing one beside it), so the
# run does not depend on the footstep planner. Foot frames sit 0.035 m behind the sole centres, so
# a frame at x = 0.30 puts the sole centre on the first tread's centre (0.335).
name: stairs_up
robot: g1
terrain:
  resolution: 0.02
  size: [3.5, 2.0]
  origin: [-1.0, -1.0]
  features:
    - {type: stairs, start: [0.185, 0.0], yaw: 0.0, width: 1.4, steps: 3, tread: 0.30, riser: 0.12}
    - {type: box, center: [1.485, 0.0], size: [0.8, 1.4], height: 0.36, yaw: 0.0}   # landing after the third tread
start: [-0.30, 0.0, 0.0]
tasks:
  - type: footsteps
    steps:
      - {side: left, xy: [0.0, 0.12]}     # flat approach: the toes 6 cm short of the first riser
      - {side: right, xy: [0.0, -0.12]}
      - {side: left, xy: [0.30, 0.12]}    # tread 1 (z 0.12)
      - {side: right, xy: [0.30, -0.12]}
      - {side: left, xy: [0.60, 0.12]}    # tread 2 (z 0.24)
      - {side: right, xy: [0.60, -0.12]}
      - {side: left, xy: [0.90, 0.12]}    # tread 3 (z 0.36)
      - {side: right, xy: [0.90, -0.12]}
      - {side: left, xy: [1.20, 0.12]}    # landing (z 0.36)
      - {side: right, xy: [1.20, -0.12]}
  - {type: stand, duration: 1.0}
