name: via/m3-obstacle/1
description: "suite armplan-v1: via m3-obstacle, instance 1 (3 links, 3 via points, 1 obstacle)"
robot:
  lengths: [1, 1, 0.5]
  masses: [1, 1, 0.5]
  torque_limits: [45, 20, 5]
  gravity: 9.8100000000000005
start:
  joints_deg: [112.53470420820098, -68.142377701566133, -64.710497995065367]
goal:
  position: [-1.3703006892228384, 0.54045914730705413]
  elbow: positive
via_points: 3
obstacles:
  - center: [-0.5, 1.8]
    radius: 0.34999999999999998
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

