name: arms/n5/2
description: "suite armplan-v1: arms n5, instance 2 (5 links, 1 via point, 0 obstacles)"
robot:
  lengths: [0.5, 0.5, 0.5, 0.5, 0.5]
  masses: [0.5, 0.5, 0.5, 0.5, 0.5]
  torque_limits: [55.181249999999999, 36.787500000000001, 22.072499999999998, 11.036249999999999, 3.67875]
  gravity: 9.8100000000000005
start:
  joints_deg: [114.74456969838822, -51.074213065227532, 22.490371843079515, 61.21262226243536, -13.054456091044022]
goal:
  position: [-1.0200342211506177, 0.15913886726206064]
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

