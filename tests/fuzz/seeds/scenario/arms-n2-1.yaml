name: arms/n2/1
description: "suite armplan-v1: arms n2, instance 1 (2 links, 1 via point, 0 obstacles)"
robot:
  lengths: [1.25, 1.25]
  masses: [1.25, 1.25]
  torque_limits: [68.9765625, 22.9921875]
  gravity: 9.8100000000000005
start:
  joints_deg: [117.05368186302644, -58.285747494782825]
goal:
  position: [-1.0263940279749528, 0.090113303264672595]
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

