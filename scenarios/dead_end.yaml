# A U of 0.8 m walls round the start, open behind it, and the goal beyond the U's closed end:
# the planner turns the feet on the spot, walks out of the U's open end and round a wall's end
# (the cost-to-go field prices the detour; plateaus make the step search greedier at the hairpin).
name: dead_end
robot: g1
terrain:
  resolution: 0.02
  size: [4.6, 3.0]
  origin: [-1.6, -1.5]
  features:
    - {type: box, center: [0.82, 0.0], size: [0.14, 1.1], height: 0.8}
    - {type: box, center: [0.23, 0.48], size: [1.3, 0.14], height: 0.8}
    - {type: box, center: [0.23, -0.48], size: [1.3, 0.14], height: 0.8}
start: [0.0, 0.0, 0.0]
tasks:
  - {type: stand, duration: 0.5}
  - {type: footsteps, goal: [2.15, 0.1, 0.0]}
  - {type: stand, duration: 1.0}
