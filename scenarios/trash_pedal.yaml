# Paper Fig. 1 (middle): walk to the trash by velocity tracking, adjust footholds to pick it up,
# walk to the bin, step on its pedal by foothold tracking and drop the trash in.
# The bin and its pedal are terrain (fixed), so the filter sees the pedal as a foothold.
name: trash_pedal
robot: g1
terrain:
  resolution: 0.02
  size: [5.0, 4.0]
  origin: [-1.0, -2.0]
  features:
    - {type: box, center: [3.05, -0.35], size: [0.36, 0.36], height: 0.50, yaw: 0.0}   # bin
    - {type: box, center: [2.71, -0.35], size: [0.30, 0.16], height: 0.04, yaw: 0.0}   # pedal, long enough for the sole
objects:
  - {name: trash, size: [0.08, 0.08, 0.26], mass: 0.3, pose: [1.1, 0.35, 0.13, 0.0]}   # a bottle standing on the floor
start: [0.0, 0.0, 0.0]
tasks:
  - {type: walk, to: [0.7, 0.2, 0.0], speed: 0.3}
  - {type: reach, object: trash, grasp: right, posture: {height: 0.58, pitch: 0.45}}
  - {type: carry, object: trash}
  # stop short of the pedal (a walking toe does not see it: stopped at x 2.4, a toe landed on its edge in 6/8
  # noisy runs); the pedal step below within the step model (0.40 m ahead, 0.16-0.40 m beside at most)
  - {type: walk, to: [2.3, -0.15, 0.0], speed: 0.3}
  - type: footsteps
    steps:
      - {side: right, xy: [2.67, -0.35], yaw: 0.0}   # the sole on the pedal, toes short of the bin
  - {type: place, object: trash, at: [3.05, -0.35, 0.62]}
  - {type: stand, duration: 1.0}
