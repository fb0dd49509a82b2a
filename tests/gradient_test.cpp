// The smooth form's gradient and constraint Jacobian (forward-mode autodiff)
// against central finite differences; the smooth objective against the exact
// criteria within its documented smoothing bound.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "problem/trajectory_problem.hpp"

using namespace armplan;

namespace {

// Random points in the bounds whose final posture is reachable and whose
// final joints are away from the +-pi wrap (where f jumps by design).
std::vector<std::vector<double>> sample_points(const TrajectoryProblem& p, int count,
                                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> out;
  while (static_cast<int>(out.size()) < count) {
    std::vector<double> x(p.dimension());
    for (int i = 0; i < p.dimension(); ++i)
      x[i] = std::uniform_real_distribution<double>(p.lower()[i], p.upper()[i])(rng);
    for (int i = p.layout().times(); i < p.dimension(); ++i)
      x[i] = std::uniform_real_distribution<double>(0.5, 6.0)(rng);
    const Plan plan = p.plan(x.data());
    if (!(std::abs(plan.elbow_cosine) < 0.98)) continue;
    bool near_wrap = false;
    for (double q : plan.q_final) near_wrap |= std::numbers::pi - std::abs(q) < 1e-3;
    if (near_wrap) continue;
    out.push_back(x);
  }
  return out;
}

void check_derivatives(const std::string& scenario) {
  const TrajectoryProblem p(*builtin_scenario(scenario));
  const int n = p.dimension(), m = p.num_constraints();
  for (const auto& x : sample_points(p, 12, 31)) {
    double f;
    std::vector<double> g(n), c(m), J(m * n);
    p.smooth(x.data(), &f, g.data(), c.data(), J.data());
    // values agree with the plain double evaluation
    double f0;
    std::vector<double> c0(m);
    p.smooth(x.data(), &f0, nullptr, c0.data(), nullptr);
    EXPECT_NEAR(f, f0, 1e-10 * std::abs(f0));  // Jet and double round differently
    for (int r = 0; r < m; ++r) EXPECT_NEAR(c[r], c0[r], 1e-10 * (1 + std::abs(c0[r])));

    // Five-point central differences (error O(h^4)): the torque constraints
    // of a fast random trajectory are strongly nonlinear in the segment times,
    // too much for the 3-point stencil's O(h^2) at any step above rounding.
    std::vector<double> fd_g(n), fd_J(m * n);
    for (int i = 0; i < n; ++i) {
      const double h = 1e-4 * std::max(1.0, std::abs(x[i]));
      double fv[4];
      std::vector<std::vector<double>> cv(4, std::vector<double>(m));
      const double steps[4] = {-2, -1, 1, 2};
      for (int k = 0; k < 4; ++k) {
        std::vector<double> xs = x;
        xs[i] += steps[k] * h;
        p.smooth(xs.data(), &fv[k], nullptr, cv[k].data(), nullptr);
      }
      auto d5 = [&](double fm2, double fm1, double fp1, double fp2) {
        return (8 * (fp1 - fm1) - (fp2 - fm2)) / (12 * h);
      };
      fd_g[i] = d5(fv[0], fv[1], fv[2], fv[3]);
      for (int r = 0; r < m; ++r) fd_J[r * n + i] = d5(cv[0][r], cv[1][r], cv[2][r], cv[3][r]);
    }
    double gscale = 1;
    for (double v : g) gscale = std::max(gscale, std::abs(v));
    for (int i = 0; i < n; ++i)
      EXPECT_LE(std::abs(g[i] - fd_g[i]), 1e-6 * gscale) << scenario << " gradient " << i;
    int bad = 0;
    for (int r = 0; r < m; ++r) {
      double rscale = 1;
      for (int i = 0; i < n; ++i) rscale = std::max(rscale, std::abs(J[r * n + i]));
      for (int i = 0; i < n; ++i)
        if (std::abs(J[r * n + i] - fd_J[r * n + i]) > 1e-6 * rscale) {
          ++bad;
          if (bad < 5)
            ADD_FAILURE() << "row " << r << " col " << i << ": J " << J[r * n + i] << " fd "
                          << fd_J[r * n + i];
        }
    }
    EXPECT_EQ(bad, 0) << scenario << ": Jacobian entries off by more than 1e-6 (relative)";
  }
  const EvalCounts k = p.counts();
  EXPECT_EQ(k.gradient, 12);
  EXPECT_EQ(k.jacobian, 12);
  EXPECT_EQ(k.objective, 12 * (2 + 4 * n));
  EXPECT_EQ(k.fitness, 0);
}

}  // namespace

TEST(Gradient, FreeWorkspaceMatchesFiniteDifferences) { check_derivatives("paper-free"); }
TEST(Gradient, ObstacleMatchesFiniteDifferences) { check_derivatives("paper-obstacle"); }

// Each of the (b - 1)(n + 1) smoothed terms is within `smoothing` of |.|
// (0 <= |d| - (sqrt(d^2 + e^2) - e) <= e), so the smooth objective lies in
// [exact - 2 (b - 1)(n + 1) e, exact] for weights [1, 2, 2, 1].
TEST(Gradient, SmoothObjectiveBoundsExactCriteria) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  const double e = p.scenario().smoothing;
  const int b = p.criteria_samples(), n = p.layout().joints;
  for (const auto& x : sample_points(p, 50, 32)) {
    const Criteria c = p.criteria(x.data());
    double F;
    p.smooth(x.data(), &F, nullptr, nullptr, nullptr);
    const double exact = 2 * c.f_q + 2 * c.f_c + c.t_T;
    EXPECT_LE(F, exact + 1e-12);
    EXPECT_GE(F, exact - 2.0 * (b - 1) * (n + 1) * e);
  }
}

// Torque constraints are (tau/tau_max)^2 - 1: <= 0 at every sample iff f_ot = 0.
TEST(Gradient, TorqueConstraintsAgreeWithExcessTorque) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  const int n = p.layout().joints, b = p.criteria_samples();
  int both = 0;
  for (const auto& x : sample_points(p, 200, 33)) {
    double F;
    std::vector<double> c(p.num_constraints());
    p.smooth(x.data(), &F, nullptr, c.data(), nullptr);
    double worst = -1;
    for (int r = 0; r < b * n; ++r) worst = std::max(worst, c[r]);
    const Criteria k = p.criteria(x.data());
    EXPECT_EQ(worst <= 0, k.f_ot == 0);
    both += (k.f_ot == 0);
  }
  EXPECT_GT(both, 0);
}
