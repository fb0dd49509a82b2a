// Retiming: the same path slowed by a factor, and the smallest factor that
// keeps every torque limit (dynamic time scaling).
#include "trajectory/sampling.hpp"

namespace armplan {
using namespace sampling;

std::vector<double> TrajectoryProblem::time_scaled(const double* x, double alpha) const {
  std::vector<double> y(x, x + dimension());
  for (int i = layout_.velocities(); i < layout_.times(); ++i) y[i] /= alpha;
  for (int i = layout_.times(); i < dimension(); ++i) y[i] *= alpha;
  for (int i = 0; i < dimension(); ++i)
    if (!(y[i] >= lower_[i] && y[i] <= upper_[i])) return {};
  return y;
}

Retimable::Retimed TrajectoryProblem::within_limits(const double* x, double max_alpha) const {
  const Verification v = verify(x);
  if (!v.reachable || !(v.min_clearance >= scenario_.clearance_tolerance - kContinuousClearanceSlack))
    return {};
  if (v.peak_torque_ratio <= 1.0) return {std::vector<double>(x, x + dimension()), 1.0};
  // The smallest slowing that keeps the limits: over beta = 1 / alpha^2 each
  // sample's |g + beta d| / tau_max is convex (g: gravity, d: the dynamic
  // part), so the peak is too and the betas that keep it at most 1 are an
  // interval; from alpha = 1 (outside it) steps growing fourfold find a
  // point in it, and bisection the end next to 1.
  auto keeps = [&](const std::vector<double>& y) {
    const Verification w = verify(y.data());
    return w.peak_torque_ratio <= 1.0 && w.feasible;
  };
  double lo = 1.0, hi = 0;
  Retimed out;
  for (double step = 1e-7; lo < max_alpha; step *= 4) {
    const double alpha = std::min(1.0 + step, max_alpha);
    std::vector<double> y = time_scaled(x, alpha);
    if (y.empty()) return {};
    if (keeps(y)) {
      hi = alpha;
      out = {std::move(y), hi};
      break;
    }
    lo = alpha;
  }
  if (out.x.empty()) return {};
  while (hi - lo > 1e-9 * hi) {
    const double mid = 0.5 * (lo + hi);
    std::vector<double> y = time_scaled(x, mid);
    if (!y.empty() && keeps(y)) {
      hi = mid;
      out = {std::move(y), mid};
    } else {
      lo = mid;
    }
  }
  return out;
}

}  // namespace armplan
