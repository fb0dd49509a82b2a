# The paper's case study (section 6), with the circular obstacle, with every default of
# shared/paper/formulation.md written out. Angles: *_deg in degrees; bounds in
# radians (pi may be written as "pi", "-pi", "pi/4").
name: paper-obstacle
description: Paper section 6, circular obstacle r = 0.35 m at (-0.5, 1.8)
robot:
  lengths: [1.0, 1.0, 0.5]        # m
  masses: [1.0, 1.0, 0.5]         # kg, point masses at the link tips
  torque_limits: [45, 20, 5]      # Nm
  gravity: 9.81                   # m/s^2 along -y (vertical plane)
start:
  position: [0.0, 2.3]            # m
  orientation_deg: 80             # phi_3 = q1 + q2 + q3
  elbow: positive                 # q2 > 0: (67.55, 50.40, -37.95) deg
goal:
  position: [-2.0, 0.0]           # orientation is the gene qg
  elbow: positive
via_points: 1                     # m_p
obstacles:
  - center: [-0.5, 1.8]           # m
    radius: 0.35                  # m
weights: [1, 2, 2, 1]             # beta_1..4: f_ot, f_q, f_c, t_T
bounds:                           # eqs. 34-37
  via_angle: [-pi, pi]
  final_orientation: [-pi, pi]
  via_velocity: [-pi/4, pi/4]
  segment_time: [0.1, 8]
samples_per_segment: 50           # b = 50 (m_p + 1) - m_p = 99
verification:
  samples_per_segment: 2000
  torque_tolerance: 1.0e-3        # feasible: peak |tau|/tau_max <= 1 + 1e-3
  clearance_tolerance: 0.0        # feasible: min clearance >= 0 m
smooth:                           # the constrained form for gradient solvers
  clearance_margin: 0.0           # m, clearance >= radius + margin
  torque_margin: 0.0              # |tau| <= (1 - margin) tau_max
  smoothing: 1.0e-4               # |d| ~ sqrt(d^2 + s^2) - s
  exchange_rounds: 10             # dense-check failures added as constraints, re-polished
