# Long strides on flat ground: ten explicit 0.38 m steps (0.25 m apart), the length the planner lays
# from the last stone of stepping_stones and bullet_dodge and across gaps, then the feet squared.
name: long_strides
robot: g1
terrain:
  resolution: 0.02
  size: [6.0, 3.0]
  origin: [-1.0, -1.5]
  features: []
start: [0.0, 0.0, 0.0]
tasks:
  - {type: stand, duration: 0.5}
  - type: footsteps
    steps:
      - {side: left, xy: [0.19, 0.125]}
      - {side: right, xy: [0.57, -0.125]}
      - {side: left, xy: [0.95, 0.125]}
      - {side: right, xy: [1.33, -0.125]}
      - {side: left, xy: [1.71, 0.125]}
      - {side: right, xy: [2.09, -0.125]}
      - {side: left, xy: [2.47, 0.125]}
      - {side: right, xy: [2.85, -0.125]}
      - {side: left, xy: [3.23, 0.125]}
      - {side: right, xy: [3.61, -0.125]}
      - {side: left, xy: [3.61, 0.125]}
  - {type: stand, duration: 1.0}
