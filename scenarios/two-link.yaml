# A 2R arm with two via points and two obstacles: not in the paper, a check
# that nothing in armplan is tied to the case study.
name: two-link
description: 2R arm, two via points, two obstacles
robot:
  lengths: [1.0, 0.8]
  masses: [1.0, 0.5]
  torque_limits: [30, 10]
start:
  position: [1.2, 0.9]
  elbow: positive
goal:
  position: [-1.3, 0.5]
  elbow: negative
via_points: 2
obstacles:
  - center: [0.0, 1.6]
    radius: 0.2
  - center: [-1.6, 1.2]
    radius: 0.25
