// Scalar types the problem is instantiated for: double and a forward-mode
// autodiff Jet (Ceres' header-only ceres::Jet: the trajectory's coefficients
// for the analytic derivatives, and the whole smooth form for their
// reference, TrajectoryProblem::smooth_autodiff). Templates in model/ and trajectory/ are
// defined in .cpp files and explicitly instantiated for exactly these two.
#pragma once

#include <ceres/jet_fwd.h>

namespace armplan {

// Width of one forward-mode pass: the case study's 9 genes fit in one pass;
// larger decision vectors are differentiated in chunks of this many columns.
inline constexpr int kJetWidth = 9;
using Jet = ceres::Jet<double, kJetWidth>;

inline double value_of(double x) { return x; }
template <typename T, int N>
double value_of(const ceres::Jet<T, N>& x) { return x.a; }

}  // namespace armplan
