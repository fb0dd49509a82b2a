// The smooth form's derivatives (TrajectoryProblem::evaluate_smooth's
// gradient and constraint Jacobian) by the chain rule written out, along one
// chunk of gene directions at a time. Internal to trajectory/: the caller
// (trajectory_problem.cpp) differentiates the trajectory's coefficients by
// Jets and hands this kernel plain arrays; the kernel does the per-sample
// work (polynomials, kinematics, dynamics, objective and constraint rows).
//
// One definition (smooth_tangents_impl.hpp), compiled three times: baseline
// x86-64, AVX2 and AVX-512, each in a file of its own with that set's flags
// and floating-point contraction off, so the three give the same bits
// (tests/gradient_test.cpp checks it); run() picks the widest the CPU has.
#pragma once

#include "trajectory/simd_fitness.hpp"

namespace armplan::tangents {

// The chunk widths the kernel is compiled for: a chunk's cost is its lanes,
// so a problem of up to 24 genes takes one chunk of the narrowest width that
// holds it (9: the case study's 9 genes; 16: 10 to 16; 24: 17 to 24) and a
// larger one chunks of 24. width_for(dim) is that choice.
inline constexpr int kWidths[] = {9, 16, 24};
inline constexpr int kMaxWidth = 24;
inline constexpr int width_for(int dim) { return dim <= 9 ? 9 : dim <= 16 ? 16 : 24; }

struct Input {
  int joints = 0, segments = 0, per_segment = 0;
  int dim = 0, c0 = 0, width = 0;  // this chunk: genes c0 .. c0 + width - 1
  int stride = 9;                  // the chunk's width: one of kWidths, >= width
  bool dynamics = false;           // the Jacobian's rows too (else the gradient only)
  // Every sample's joint end points, [sample][joint][x, y], as the value
  // code computed them (TrajectoryProblem::smooth_value).
  const double* positions = nullptr;
  // The trajectory: [segment][joint][6] coefficients, [segment][joint][5]
  // derivative products (Trajectory::derivatives), [segment] durations;
  // their tangents [segment][joint][6][stride] and [segment][stride].
  const double* coefficients = nullptr;
  const double* derivatives = nullptr;
  const double* durations = nullptr;
  const double* coefficient_tangents = nullptr;
  const double* duration_tangents = nullptr;
  // The arm: masses, (1 - torque_margin) x torque limits; gravity.
  const double* masses = nullptr;
  const double* limits = nullptr;
  double gravity = 0;
  // Obstacles: x, y, radius + clearance margin for each.
  const double* obstacles = nullptr;
  int obstacle_count = 0;
  double smoothing = 0;
  const double* weights = nullptr;  // the scenario's 4 weights
};

// gradient: stride entries (the objective's derivatives along the chunk's
// directions; the time genes' weight included); jacobian: row-major
// rows x dim, columns c0 .. c0 + width - 1 of every torque and clearance row
// written (the reach row is the caller's).
void run(simd::Arch arch, const Input& in, double* gradient, double* jacobian);

// The kernels, one per arch (smooth_tangents*.cpp).
void run_baseline(const Input& in, double* gradient, double* jacobian);
void run_avx2(const Input& in, double* gradient, double* jacobian);
void run_avx512(const Input& in, double* gradient, double* jacobian);

}  // namespace armplan::tangents
