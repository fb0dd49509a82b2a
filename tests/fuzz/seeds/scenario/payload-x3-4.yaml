name: payload/x3/4
description: "suite armplan-v1: payload x3, instance 4 (3 links, 1 via point, 0 obstacles)"
robot:
  lengths: [1, 1, 0.5]
  masses: [1, 1, 1.5]
  torque_limits: [45, 20, 5]
  gravity: 9.8100000000000005
start:
  joints_deg: [88.261194098600413, -44.994229360859734, 69.034578716399949]
goal:
  position: [-0.74499389106469527, 0.67221892826679819]
  elbow: positive
via_points: 1
obstacles:
  []
weights: [1, 2, 2, 1]
bounds:
  via_angle: [-3.1415926535897931, 3.1415926535897931]
  final_orientation: [-3.1415926535897931, 3.1415926535897931]
  via_velocity: [-0.78539816339744828, 0.78539816339744828]
  segment_time: [0.10000000000000001, 8]
samples_per_segment: 50
verification:
  samples_per_segment: 2000
  torque_tolerance: 0.001
  clearance_tolerance: 0
smooth:
  clearance_margin: 0.0050000000000000001
  torque_margin: 0
  smoothing: 0.0001

