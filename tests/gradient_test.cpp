// The smooth form's gradient and constraint Jacobian (forward-mode autodiff)
// against central finite differences; the smooth objective against the exact
// criteria within its documented smoothing bound.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <algorithm>

#include "armplan/io/scenario_yaml.hpp"
#include "armplan/model/robot.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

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

// A problem wider than one kernel pass: 4 joints, 3 via points and an
// obstacle, 30 genes (passes of 24 and 6).
Scenario thirty_genes() {
  Scenario s = suite_instance("arms/n4/3");
  s.via_points = 3;
  s.obstacles.push_back({0.4, 0.9, 0.1});
  validate(s, "test");
  return s;
}

void check_derivatives_of(const Scenario& sc, const std::string& scenario, int genes) {
  const TrajectoryProblem p(sc);
  const int n = p.dimension(), m = p.num_constraints();
  ASSERT_EQ(n, genes);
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
    // A clearance row is only C1 where the closest point of a link switches
    // between its interior and an end: an entry that misses at h = 1e-4 is
    // checked again at h = 1e-6, which no longer straddles the switch.
    std::vector<double> fd_g(n), fd_J(m * n), fd_J_fine(m * n);
    auto differences = [&](double rel, std::vector<double>& grad, std::vector<double>& jac) {
      for (int i = 0; i < n; ++i) {
        const double h = rel * std::max(1.0, std::abs(x[i]));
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
        grad[i] = d5(fv[0], fv[1], fv[2], fv[3]);
        for (int r = 0; r < m; ++r) jac[r * n + i] = d5(cv[0][r], cv[1][r], cv[2][r], cv[3][r]);
      }
    };
    differences(1e-4, fd_g, fd_J);
    std::vector<double> unused(n);
    differences(1e-6, unused, fd_J_fine);
    double gscale = 1;
    for (double v : g) gscale = std::max(gscale, std::abs(v));
    for (int i = 0; i < n; ++i)
      EXPECT_LE(std::abs(g[i] - fd_g[i]), 1e-6 * gscale) << scenario << " gradient " << i;
    int bad = 0;
    for (int r = 0; r < m; ++r) {
      double rscale = 1;
      for (int i = 0; i < n; ++i) rscale = std::max(rscale, std::abs(J[r * n + i]));
      for (int i = 0; i < n; ++i)
        if (std::abs(J[r * n + i] - fd_J[r * n + i]) > 1e-6 * rscale &&
            std::abs(J[r * n + i] - fd_J_fine[r * n + i]) > 1e-6 * rscale) {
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
  EXPECT_EQ(k.objective, 12 * (2 + 8 * n));
  EXPECT_EQ(k.fitness, 0);
}

void check_derivatives(const std::string& scenario) {
  check_derivatives_of(*builtin_scenario(scenario), scenario, 9);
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
  const ConstraintLayout rows = p.constraint_layout();
  int both = 0;
  for (const auto& x : sample_points(p, 200, 33)) {
    double F;
    std::vector<double> c(p.num_constraints());
    p.smooth(x.data(), &F, nullptr, c.data(), nullptr);
    double worst = -1;
    for (int k = 0; k < rows.samples; ++k)
      for (int i = 0; i < rows.joints; ++i) worst = std::max(worst, c[rows.torque(k, i)]);
    const Criteria k = p.criteria(x.data());
    EXPECT_EQ(worst <= 0, k.f_ot == 0);
    both += (k.f_ot == 0);
  }
  EXPECT_GT(both, 0);
}

// The named rows hold what their names say: at every criteria sample, the
// torque rows (tau_i / tau_i,max)^2 - 1 from the trajectory and Newton-Euler,
// the clearance rows 1 - d^2 / (r + margin)^2 with d from a point-to-segment
// distance written here; the reach row the elbow cosine's c^2 - 1; every row
// described back to its block, sample and index.
TEST(Constraints, NamedRowsHoldWhatTheirNamesSay) {
  const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  const Scenario& s = p.scenario();
  const ConstraintLayout rows = p.constraint_layout();
  ASSERT_EQ(rows.size(), p.num_constraints());
  const int n = rows.joints, S = s.samples_per_segment;
  for (const auto& x : sample_points(p, 5, 34)) {
    double F;
    std::vector<double> c(p.num_constraints());
    p.smooth(x.data(), &F, nullptr, c.data(), nullptr);
    const Plan plan = p.plan(x.data());
    ASSERT_TRUE(plan.trajectory.has_value());
    const Trajectory<double>& traj = *plan.trajectory;
    int sample = 0;
    for (int seg = 0; seg < traj.segments(); ++seg)
      for (int k = (seg == 0 ? 0 : 1); k < S; ++k, ++sample) {
        const double t = traj.duration(seg) * k / (S - 1.0);
        std::vector<double> q(n), qd(n), qdd(n), tau(n);
        std::vector<Vec2<double>> pts(n);
        traj.evaluate(seg, t, q.data(), qd.data(), qdd.data());
        inverse_dynamics(s.robot, q.data(), qd.data(), qdd.data(), tau.data());
        forward_kinematics(s.robot, q.data(), pts.data());
        for (int i = 0; i < n; ++i) {
          const double r = tau[i] / s.robot.torque_limits[i];
          EXPECT_NEAR(c[rows.torque(sample, i)], r * r - 1, 1e-12 * (1 + r * r));
        }
        for (int o = 0; o < rows.obstacles; ++o) {
          double ax = 0, ay = 0;
          for (int l = 0; l < n; ++l) {
            const double bx = pts[l].x, by = pts[l].y, cx = s.obstacles[o].x, cy = s.obstacles[o].y;
            const double u = std::clamp(((cx - ax) * (bx - ax) + (cy - ay) * (by - ay)) /
                                            ((bx - ax) * (bx - ax) + (by - ay) * (by - ay)),
                                        0.0, 1.0);
            const double d = std::hypot(ax + u * (bx - ax) - cx, ay + u * (by - ay) - cy);
            const double R = s.obstacles[o].radius + s.clearance_margin;
            EXPECT_NEAR(c[rows.clearance(sample, o, l)], 1 - d * d / (R * R), 1e-12);
            ax = bx;
            ay = by;
          }
        }
      }
    EXPECT_EQ(sample, rows.samples);
    EXPECT_NEAR(c[rows.reach()], plan.elbow_cosine * plan.elbow_cosine - 1, 1e-15);
  }
  for (int r = 0; r < rows.size(); ++r) {
    const ConstraintLayout::Row d = rows.describe(r);
    switch (d.block) {
      case ConstraintLayout::Block::torque: EXPECT_EQ(rows.torque(d.sample, d.joint), r); break;
      case ConstraintLayout::Block::clearance:
        EXPECT_EQ(rows.clearance(d.sample, d.obstacle, d.link), r);
        break;
      case ConstraintLayout::Block::reach: EXPECT_EQ(rows.reach(), r); break;
      case ConstraintLayout::Block::deadline: ADD_FAILURE() << "no deadline row here"; break;
    }
  }
  EXPECT_EQ(rows.describe_text(rows.clearance(11, 0, 2)), "clearance, sample 12, obstacle 1, link 3");
  EXPECT_EQ(rows.describe_text(rows.torque(0, 1)), "torque, sample 1, joint 2");
  EXPECT_EQ(rows.describe_text(rows.reach()), "reach");
  // worst_constraint: the largest row and its value, uncounted.
  for (const auto& x : sample_points(p, 5, 35)) {
    double F;
    std::vector<double> c(p.num_constraints());
    p.smooth(x.data(), &F, nullptr, c.data(), nullptr);
    const auto it = std::max_element(c.begin(), c.end());
    const long before = p.counts().objective;
    const WorstConstraint w = p.worst_constraint(x.data());
    EXPECT_EQ(p.counts().objective, before);
    EXPECT_EQ(w.row, it - c.begin());
    EXPECT_EQ(w.value, *it);
  }
}

// A shipped scenario with more than 9 genes: the trajectory's tangents take
// two Jet passes of 9 directions into one kernel pass of 16
// (scenarios/two-link.yaml: 11 genes).
TEST(Gradient, MultiPassJacobianMatchesFiniteDifferences) {
  check_derivatives_of(load_scenario_file(std::string(ARMPLAN_SOURCE_DIR) + "/scenarios/two-link.yaml"),
                       "two-link", 11);
}

// The analytic derivatives (the chain rule written out) against forward-mode
// autodiff through the value code (smooth_autodiff: Ceres' Jets), on shipped
// scenarios and suite instances of every shape the suite has: 2 to 5 joints,
// 0 (paper-obstacle without its via point) to 3 via points, 0 to 3
// obstacles, payloads; 9, 12, 15, 16, 23 and 30 genes (kernel passes of 9,
// 16, 24, and 24 then 6 directions). Values: bit for bit those of the value-only call. Derivatives: to
// rounding, 1e-9 of the row's largest entry (the two round differently where
// the trajectory's coefficients cancel: up to 5e-11 seen on
// via/m3-obstacle/3's torque rows and on a final sample's clearance row,
// whose true derivative in t_2 is 0: 3e-13 here, -1.2e-11 by the Jets); a
// wrong or missing term would be off by far more. The derivative kernels of
// every instruction set the CPU has: bit for bit the baseline kernel's.
TEST(Gradient, AnalyticDerivativesMatchAutodiff) {
  std::vector<Scenario> scenarios = {*builtin_scenario("paper-free"),
                                     *builtin_scenario("paper-obstacle"),
                                     load_scenario_file(std::string(ARMPLAN_SOURCE_DIR) +
                                                        "/scenarios/two-link.yaml")};
  for (const char* id : {"obstacles/k1/1", "obstacles/k3/3", "arms/n2/1", "arms/n4/3",
                         "arms/n5/4", "via/m2-free/2", "via/m3-obstacle/3",
                         "payload/x3/5"})
    scenarios.push_back(suite_instance(id));
  scenarios.push_back(thirty_genes());
  // No via point: one quintic.
  Scenario single = *builtin_scenario("paper-obstacle");
  single.via_points = 0;
  validate(single, "test");
  scenarios.push_back(single);
  for (const Scenario& sc : scenarios) {
    const TrajectoryProblem p(sc);
    const int n = p.dimension(), m = p.num_constraints();
    for (const auto& x : sample_points(p, 6, 7)) {
      double f, fa, f0;
      std::vector<double> g(n), c(m), J(m * n), ga(n), ca(m), Ja(m * n), c0(m);
      p.smooth(x.data(), &f, g.data(), c.data(), J.data());
      p.smooth(x.data(), &f0, nullptr, c0.data(), nullptr);
      EXPECT_EQ(f, f0) << sc.name;
      EXPECT_EQ(c, c0) << sc.name;
      p.smooth_autodiff(x.data(), &fa, ga.data(), ca.data(), Ja.data());
      double gscale = 1;
      for (double v : ga) gscale = std::max(gscale, std::abs(v));
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(g[i], ga[i], 1e-9 * gscale) << sc.name << " gradient " << i;
      int bad = 0;
      for (int r = 0; r < m; ++r) {
        double rscale = 1;
        for (int i = 0; i < n; ++i) rscale = std::max(rscale, std::abs(Ja[r * n + i]));
        for (int i = 0; i < n; ++i)
          if (!(std::abs(J[r * n + i] - Ja[r * n + i]) <= 1e-9 * rscale) && ++bad < 5)
            ADD_FAILURE() << sc.name << " row " << r << " (" << p.constraint_layout().describe_text(r)
                          << ") col " << i << ": " << J[r * n + i] << " autodiff " << Ja[r * n + i];
      }
      EXPECT_EQ(bad, 0) << sc.name;
      // The gradient alone (no Jacobian asked for) is the same.
      std::vector<double> g1(n);
      p.smooth(x.data(), &f, g1.data(), nullptr, nullptr);
      EXPECT_EQ(g1, g) << sc.name;
      // Every derivative kernel this CPU runs gives the baseline kernel's bits.
      std::vector<double> gb(n), cb(m), Jb(m * n);
      double fb;
      p.smooth_derivatives(simd::Arch::none, x.data(), &fb, gb.data(), cb.data(), Jb.data());
      for (simd::Arch arch : {simd::Arch::avx2, simd::Arch::avx512}) {
        if (arch == simd::Arch::avx512 && simd::best_arch() != simd::Arch::avx512) continue;
        if (simd::best_arch() == simd::Arch::none) continue;
        std::vector<double> gk(n), ck(m), Jk(m * n);
        double fk;
        p.smooth_derivatives(arch, x.data(), &fk, gk.data(), ck.data(), Jk.data());
        EXPECT_EQ(fk, fb) << sc.name << " " << simd::to_string(arch);
        EXPECT_EQ(gk, gb) << sc.name << " " << simd::to_string(arch);
        EXPECT_EQ(ck, cb) << sc.name << " " << simd::to_string(arch);
        EXPECT_EQ(Jk, Jb) << sc.name << " " << simd::to_string(arch);
      }
    }
  }
}

// The kernel's pass width (9, 16 or 24 directions; smooth_tangents.hpp) is
// a matter of speed: every width gives the bits of every other, on 9, 12,
// 23 and 30 genes (thirty_genes(), also in the test above against autodiff).
TEST(Gradient, EveryPassWidthGivesTheSameBits) {
  std::vector<Scenario> scenarios = {*builtin_scenario("paper-obstacle"),
                                     suite_instance("arms/n4/3"),
                                     suite_instance("via/m3-obstacle/3"), thirty_genes()};
  for (const Scenario& sc : scenarios) {
    const TrajectoryProblem p(sc);
    const int n = p.dimension(), m = p.num_constraints();
    for (const auto& x : sample_points(p, 3, 8)) {
      std::vector<double> g0(n), c0(m), J0(m * n);
      double f0;
      p.smooth_derivatives(simd::best_arch(), x.data(), &f0, g0.data(), c0.data(), J0.data());
      for (int width : {9, 16, 24}) {
        std::vector<double> g(n), c(m), J(m * n);
        double f;
        p.smooth_derivatives(simd::best_arch(), x.data(), &f, g.data(), c.data(), J.data(), width);
        EXPECT_EQ(f, f0) << sc.name << " width " << width;
        EXPECT_EQ(g, g0) << sc.name << " width " << width;
        EXPECT_EQ(J, J0) << sc.name << " width " << width;
        // The gradient alone: the same.
        std::vector<double> g1(n);
        p.smooth_derivatives(simd::best_arch(), x.data(), &f, g1.data(), nullptr, nullptr, width);
        EXPECT_EQ(g1, g0) << sc.name << " width " << width;
      }
    }
  }
  const TrajectoryProblem p(scenarios[0]);
  std::vector<double> x = sample_points(p, 1, 9)[0], g(9);
  double f;
  EXPECT_THROW(p.smooth_derivatives(simd::best_arch(), x.data(), &f, g.data(), nullptr, nullptr, 12),
               std::invalid_argument);
}

// A deadline (Scenario::max_time, the epsilon-constraint of armplan pareto):
// one row t_T / max_time - 1 after the reach row, its Jacobian 1 / max_time
// on each segment time and 0 elsewhere (hand-computed), the same as the
// Jets'; the dense check fails a trajectory longer than the deadline.
TEST(Gradient, DeadlineRow) {
  Scenario s = *builtin_scenario("paper-obstacle");
  s.max_time = 3.0;
  validate(s, "test");
  const TrajectoryProblem p(s);
  const ConstraintLayout rows = p.constraint_layout();
  ASSERT_TRUE(rows.deadline);
  EXPECT_EQ(p.num_constraints(), rows.reach() + 2);
  EXPECT_EQ(rows.describe_text(rows.deadline_row()), "deadline");
  const int n = p.dimension(), m = p.num_constraints();
  for (const auto& x : sample_points(p, 4, 41)) {
    double f, fa;
    std::vector<double> g(n), c(m), J(m * n), ga(n), ca(m), Ja(m * n);
    p.smooth(x.data(), &f, g.data(), c.data(), J.data());
    p.smooth_autodiff(x.data(), &fa, ga.data(), ca.data(), Ja.data());
    double total = 0;
    for (int i = p.layout().times(); i < n; ++i) total += x[i];
    EXPECT_NEAR(c[rows.deadline_row()], total / 3.0 - 1.0, 1e-15);
    for (int i = 0; i < n; ++i) {
      const double expect = i >= p.layout().times() ? 1.0 / 3.0 : 0.0;
      EXPECT_EQ(J[rows.deadline_row() * n + i], expect) << "gene " << i;
      EXPECT_NEAR(Ja[rows.deadline_row() * n + i], expect, 1e-15);
    }
    std::vector<double> y = x;
    for (int i = p.layout().times(); i < n; ++i) y[i] = 0.5;  // t_T = 1 s: within the deadline
    const Verification slow = p.verify(x.data());
    if (total > 3.0 * (1 + kDeadlineTolerance)) {
      EXPECT_FALSE(slow.feasible);
    }
    Scenario free_of_it = s;
    free_of_it.max_time = std::numeric_limits<double>::infinity();
    validate(free_of_it, "test");
    const TrajectoryProblem q(free_of_it);
    EXPECT_EQ(p.verify(y.data()).feasible, q.verify(y.data()).feasible);
  }
}
