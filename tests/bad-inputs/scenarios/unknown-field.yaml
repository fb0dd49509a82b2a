# expect 2: armplan: error: {file}: field 'colour': unknown field (expected one of: name, description, robot, start, goal, via_points, obstacles, weights, bounds, max_time, samples_per_segment, verification, smooth)
name: paper/free
description: "suite armplan-v1: the paper's case study (3 links, 1 via point, 0 obstacles)"
robot:
  lengths: [1, 1, 0.5]
  masses: [1, 1, 0.5]
  torque_limits: [45, 20, 5]
  gravity: 9.8100000000000005
start:
  position: [0, 2.2999999999999998]
  orientation_deg: 80
  elbow: positive
goal:
  position: [-2, 0]
  elbow: positive
via_points: 1
colour: red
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

