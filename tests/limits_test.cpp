// The trajectory problem's limits beyond its samples: the same path retimed,
// the tightened view, the pinned-genes view of the collapsed start, and no
// answer reported feasible that dips between the samples (against a 100x
// finer scan written here).
#include <gtest/gtest.h>

#include "exchange_util.hpp"
#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "armplan/solvers/solvers.hpp"
#include "armplan/optimizers/chain.hpp"
#include "armplan/core/evaluation_log.hpp"
#include "core/pinned_genes.hpp"
#include "util/rng.hpp"
#include "armplan/model/robot.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

#include <nlopt.hpp>

using namespace armplan;

using namespace armplan::testing_util;

// Dynamic time scaling (TrajectoryProblem::time_scaled, within_limits;
// Hollerbach 1984): the scheme's polynomials are fixed by positions,
// velocities and accelerations at their ends, so times x alpha and via
// velocities / alpha give q(t / alpha). Oracle: the dense samples of the
// unscaled trajectory with time x alpha, velocity / alpha, acceleration /
// alpha^2, and the torque split by the robot's inverse dynamics into
// gravity (zero velocity and acceleration) and the rest, which scales by
// 1 / alpha^2; the criteria: the same f_q and f_c, t_T x alpha.
TEST(Retime, TimeScaledIsTheSamePathSlower) {
  for (const Scenario& s : {*builtin_scenario("paper-obstacle"), suite_instance("via/m2-free/1"),
                            suite_instance("arms/n4/1")}) {
    const TrajectoryProblem p(s);
    const int n = s.robot.dof();
    RunOptions o;  // a reachable point: a short GA's
    o.seed = 3;
    o.budget = 2000;
    const std::vector<double> x = run_spec(default_registry(), "ga", p, o).x;
    ASSERT_TRUE(std::isfinite(p.criteria(x.data()).fitness)) << s.name;
    const double alpha = 1.37;
    const std::vector<double> y = p.time_scaled(x.data(), alpha);
    ASSERT_EQ(y.size(), x.size()) << s.name;
    const std::vector<Sample> a = p.dense_samples(x.data()), b = p.dense_samples(y.data());
    ASSERT_EQ(a.size(), b.size()) << s.name;
    ASSERT_GT(a.size(), 1000u);
    double worst_q = 0, worst_qd = 0, worst_qdd = 0, worst_tau = 0;
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(b[k].t, alpha * a[k].t, 1e-12 * (1 + b[k].t));
      EXPECT_NEAR(b[k].x, a[k].x, 1e-9);
      EXPECT_NEAR(b[k].y, a[k].y, 1e-9);
      std::vector<double> zero(n, 0.0), g(n);
      inverse_dynamics(s.robot, a[k].q.data(), zero.data(), zero.data(), g.data());
      for (int i = 0; i < n; ++i) {
        worst_q = std::max(worst_q, std::abs(b[k].q[i] - a[k].q[i]));
        worst_qd = std::max(worst_qd, std::abs(b[k].qd[i] - a[k].qd[i] / alpha));
        worst_qdd = std::max(worst_qdd, std::abs(b[k].qdd[i] - a[k].qdd[i] / (alpha * alpha)));
        worst_tau = std::max(worst_tau, std::abs(b[k].tau[i] - (g[i] + (a[k].tau[i] - g[i]) /
                                                                       (alpha * alpha))));
      }
    }
    EXPECT_LT(worst_q, 1e-9) << s.name;
    EXPECT_LT(worst_qd, 1e-9) << s.name;
    EXPECT_LT(worst_qdd, 1e-8) << s.name;
    EXPECT_LT(worst_tau, 1e-8) << s.name;
    const Criteria ca = p.criteria(x.data()), cb = p.criteria(y.data());
    EXPECT_NEAR(cb.f_q, ca.f_q, 1e-9 * ca.f_q) << s.name;
    EXPECT_NEAR(cb.f_c, ca.f_c, 1e-9 * ca.f_c) << s.name;
    EXPECT_NEAR(cb.t_T, alpha * ca.t_T, 1e-12 * cb.t_T) << s.name;
    // A factor that pushes a gene out of its bounds gives nothing.
    EXPECT_TRUE(p.time_scaled(x.data(), 20.0).empty()) << s.name;
  }
}

// within_limits on a point over a torque limit: the paper-free optimum of
// a short run on a robot with every torque limit 3% lower. The answer keeps
// the limits (by a dense scan written here), is the smallest such slowing
// (1e-7 less does not keep them), and costs exactly (alpha - 1) t_T (less
// the excess torque it removes) in
// fitness; a point within the limits comes back as it is; a robot whose
// gravity torque alone is over a limit gives nothing.
TEST(Retime, WithinLimitsIsTheSmallestSlowingThatKeepsTheLimits) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  RunOptions o;
  o.seed = 1;
  o.budget = 6000;
  const std::vector<double> opt = run_spec(default_registry(), "ga>ipopt", p, o).x;
  Scenario lower = *builtin_scenario("paper-free");
  for (double& limit : lower.robot.torque_limits) limit *= 0.97;
  validate(lower, "test");
  const TrajectoryProblem q(lower);
  auto peak = [&](const std::vector<double>& x) {  // by the brute-force scan above
    double r = -INFINITY;  // paper-free has no obstacle: every row is a joint's torque
    for (const std::vector<double>& row : scan(q, x.data(), 0).excess)
      for (double e : row) r = std::max(r, 1 + e);
    return r;
  };
  ASSERT_GT(peak(opt), 1.0 + 1e-2) << "the premise: over a limit";
  const Retimable::Retimed r = q.within_limits(opt.data(), 1.1);
  ASSERT_FALSE(r.x.empty());
  EXPECT_GT(r.alpha, 1.0);
  EXPECT_LE(r.alpha, 1.1);
  EXPECT_LE(peak(r.x), 1.0);
  EXPECT_GT(peak(q.time_scaled(opt.data(), r.alpha * (1 - 1e-7))), 1.0);
  EXPECT_TRUE(q.verify(r.x.data()).feasible);
  const Criteria before = p.criteria(opt.data()), after = q.criteria(r.x.data());
  ASSERT_EQ(after.f_ot, 0.0);
  // The answer may keep p's limits only within the verification's tolerance
  // (a run stopped at its budget answers with the best verified point): its
  // excess torque on p is not part of the slowing's cost.
  EXPECT_NEAR(after.fitness - (before.fitness - lower.weights[0] * before.f_ot),
              lower.weights[3] * (r.alpha - 1) * before.t_T, 1e-9);
  // Within the limits already: the point itself.
  const Retimable::Retimed same = q.within_limits(r.x.data(), 1.1);
  EXPECT_EQ(same.x, r.x);
  EXPECT_EQ(same.alpha, 1.0);
  // Not allowed to slow down enough: nothing.
  EXPECT_TRUE(q.within_limits(opt.data(), 1.0 + 1e-6).x.empty());
  // Gravity alone over the limit of joint 2 (the arm held still anywhere
  // near its start posture needs several Nm there): no slowing helps.
  Scenario weak = *builtin_scenario("paper-free");
  weak.robot.torque_limits[1] = 1.0;
  validate(weak, "test");
  EXPECT_TRUE(TrajectoryProblem(weak).within_limits(opt.data(), 2.0).x.empty());
}

// SemiInfinite::tightened (TrajectoryProblem: the torque limits 3e-5 tighter, for
// the hybrid's last solve where an answer is over a limit that no slowing
// keeps). The construction: the sampled optimum on a robot whose every
// torque limit is its dense-grid peak / (1 - 1e-5), so the peak ratio is
// 1 - 1e-5: within the limits, and over the tightened limits by more than
// the rounds' slack. Oracle: the plain problem's rows and the brute-force
// scan. The view: the same objective, fitness, verification and clearance
// rows; torque rows (ratio / (1 - 3e-5))^2 - 1 at the samples and at the
// points its rounds add; its exact rounds add the true worst instant of
// every torque row off the criteria samples (the plain problem's add none
// there), and their rows are tightened too; every call is charged to the
// problem.
TEST(Tightened, TorqueRowsKeepTheMarginAndTheRoundsAddWhereTheyBreakIt) {
  const std::vector<double>& x = sampled_optimum();
  Scenario s = coarse(2000, 10);
  {
    const TrajectoryProblem plain(s);
    const Grid g = scan(plain, x.data(), 0);
    for (int j = 0; j < s.robot.dof(); ++j) {
      double ratio = 0;
      for (const std::vector<double>& row : g.excess) ratio = std::max(ratio, row[j] + 1);
      s.robot.torque_limits[j] *= ratio / (1 - 1e-5);
    }
    validate(s, "test");
    // The scan's peaks are within ~1e-7 of the true ones: the limits once
    // more by verify()'s (continuous-time) peak, which is then 1 - 1e-5.
    const double peak = TrajectoryProblem(s).verify(x.data()).peak_torque_ratio;
    for (double& limit : s.robot.torque_limits) limit *= peak / (1 - 1e-5);
    validate(s, "test");
  }
  const TrajectoryProblem q(s);
  const double m = kTightenedTorqueMargin;
  EXPECT_DOUBLE_EQ(m, 3e-5);
  const std::unique_ptr<Problem> view = q.tightened();
  ASSERT_TRUE(view);
  const auto* tq = dynamic_cast<const TrajectoryProblem*>(view.get());
  ASSERT_TRUE(tq);
  EXPECT_NEAR(tq->scenario().torque_margin, m, 1e-15);
  EXPECT_EQ(tq->added_points(), q.added_points());
  const Verification vq = q.verify(x.data()), vt = tq->verify(x.data());
  EXPECT_NEAR(vq.peak_torque_ratio, 1 - 1e-5, 1e-12);
  EXPECT_EQ(vt.peak_torque_ratio, vq.peak_torque_ratio);
  EXPECT_EQ(tq->criteria(x.data()).fitness, q.criteria(x.data()).fitness);
  // Rows at the samples.
  const int n = s.robot.dof(), rows = q.num_constraints();
  ASSERT_EQ(view->num_constraints(), rows);
  double f0, f1;
  std::vector<double> c0(rows), c1(rows);
  q.smooth(x.data(), &f0, nullptr, c0.data(), nullptr);
  view->smooth(x.data(), &f1, nullptr, c1.data(), nullptr);
  EXPECT_EQ(f0, f1);
  int torque_rows = 0;
  for (int r = 0; r < rows; ++r) {
    if (q.constraint_layout().describe(r).block == ConstraintLayout::Block::torque) {
      EXPECT_NEAR(c1[r], (c0[r] + 1) / ((1 - m) * (1 - m)) - 1, 1e-12) << r;
      ++torque_rows;
    } else {
      EXPECT_EQ(c1[r], c0[r]) << r;
    }
  }
  EXPECT_EQ(torque_rows, q.criteria_samples() * n);
  // The exact rounds: the plain problem's add only the clearance points (no
  // torque row is over 1 + 1e-5); the view's also every torque row's worst
  // instant over (1 - m)(1 + 1e-5), by the brute-force check.
  for (const ConstraintPoint& c : q.exchange_points(x.data(), true)) {
    const Instant in = at(q, x.data(), c);
    for (int j = 0; j < n; ++j)
      EXPECT_LT(std::abs(in.tau[j]) / s.robot.torque_limits[j], 1 + kExchangeTorqueSlack);
  }
  const int plain_rows = check_added_points(q, x, true, kExchangeTorqueSlack);
  const int tight_rows = check_added_points(*tq, x, true, (1 - m) * (1 + kExchangeTorqueSlack) - 1);
  // (check_added_points: every failing row's worst point off the criteria
  // samples is added; the clearance rows fail alike in both, so the extra
  // ones are torque rows; a joint whose peak is at a sample has its row.)
  EXPECT_GT(tight_rows, plain_rows);
  const std::unique_ptr<Problem> round = capability<SemiInfinite>(*view)->exchange(x.data(), true);
  ASSERT_TRUE(round);
  const auto* tr = dynamic_cast<const TrajectoryProblem*>(round.get());
  ASSERT_TRUE(tr);
  EXPECT_NEAR(tr->scenario().torque_margin, m, 1e-15);
  const std::vector<ConstraintPoint>& pts = tr->added_points();
  std::vector<double> c2(round->num_constraints());
  round->smooth(x.data(), &f1, nullptr, c2.data(), nullptr);
  const int per = q.constraint_layout().per_sample();
  for (size_t j = 0; j < pts.size(); ++j) {
    const Instant in = at(q, x.data(), pts[j]);
    for (int r = 0; r < n; ++r) {
      const double ratio = in.tau[r] / ((1 - m) * s.robot.torque_limits[r]);
      EXPECT_NEAR(c2[rows + j * per + r], ratio * ratio - 1, 1e-9) << "point " << j << ", joint " << r;
    }
  }
  // Charged to the problem.
  const EvalCounts before = q.counts();
  view->fitness(x.data());
  round->smooth(x.data(), &f1, nullptr, c2.data(), nullptr);
  EXPECT_EQ(q.counts() - before, (EvalCounts{1, 1, 0, 1, 0}));
}

// The collapsed first segment (TrajectoryProblem::collapsed_start) and the
// view that searches it (PinnedGenes): the pins are the first via point's
// angles at the start posture and t_1 at its lower bound, so the arm is at
// the start posture, its tip at the start's, when the first segment ends
// (the dense grid's sample at t_1); the view's fitness, penalized fitness
// and smooth form are a second problem's at the full point (its gradient
// and Jacobian the free genes' columns of that problem's), and every call
// is counted on the base problem once.
TEST(PinnedGenes, CollapsedStartIsTheStartPostureAndTheViewIsTheProblemCountedOnce) {
  for (const std::string& name : {std::string("obstacles/k3/5"), std::string("via/m2-free/1")}) {
    SCOPED_TRACE(name);
    const Scenario s = suite_instance(name);
    const TrajectoryProblem p(s), oracle(s);
    const std::vector<Collapsible::Pin> pins = p.collapsed_start();
    const int n = static_cast<int>(s.start_joints.size());
    ASSERT_EQ(static_cast<int>(pins.size()), n + 1);
    for (int j = 0; j < n; ++j) {
      EXPECT_EQ(p.gene_name(pins[j].gene), "q" + std::to_string(j + 1) + (s.via_points > 1 ? "_1" : ""));
      EXPECT_EQ(pins[j].value, s.start_joints[j]);
    }
    EXPECT_EQ(p.gene_name(pins[n].gene), "t1");
    EXPECT_EQ(pins[n].value, p.lower()[pins[n].gene]);

    const PinnedGenes sub(p, pins);
    ASSERT_EQ(sub.dimension(), p.dimension() - n - 1);
    Rng rng(11);
    std::vector<double> z(sub.dimension()), good;
    int reachable = 0;
    for (int trial = 0; trial < 100; ++trial) {
      for (int k = 0; k < sub.dimension(); ++k) z[k] = rng.uniform(sub.lower()[k], sub.upper()[k]);
      const std::vector<double> x = sub.full(z);
      // The free genes in order, the pins at theirs.
      for (int k = 0, i = 0; i < p.dimension(); ++i) {
        const auto pin = std::find_if(pins.begin(), pins.end(), [i](const auto& q) { return q.gene == i; });
        if (pin != pins.end()) {
          EXPECT_EQ(x[i], pin->value);
        } else {
          EXPECT_EQ(x[i], z[k]);
          EXPECT_EQ(sub.gene_name(k), p.gene_name(i));
          EXPECT_EQ(sub.lower()[k], p.lower()[i]);
          ++k;
        }
      }
      if (!oracle.plan(x.data()).reachable) continue;
      ++reachable;
      // At the end of the first segment the arm is where it started.
      const std::vector<Sample> d = oracle.dense_samples(x.data());
      const auto at_t1 = std::min_element(d.begin(), d.end(), [&](const Sample& a, const Sample& b) {
        return std::abs(a.t - pins[n].value) < std::abs(b.t - pins[n].value);
      });
      ASSERT_NEAR(at_t1->t, pins[n].value, 1e-12);
      for (int j = 0; j < n; ++j) EXPECT_NEAR(at_t1->q[j], s.start_joints[j], 1e-12);
      EXPECT_NEAR(at_t1->x, d.front().x, 1e-12);
      EXPECT_NEAR(at_t1->y, d.front().y, 1e-12);

      EXPECT_EQ(sub.fitness(z.data()), oracle.fitness(x.data()));
      EXPECT_EQ(sub.penalized_fitness(z.data()), oracle.penalized_fitness(x.data()));
      EXPECT_EQ(sub.acceptable(z.data()), oracle.acceptable(x.data()));
      const int m = p.num_constraints(), dz = sub.dimension(), n_all = p.dimension();
      ASSERT_EQ(sub.num_constraints(), m);
      double F = 0, Fo = 0;
      std::vector<double> g(dz), c(m), J(static_cast<size_t>(m) * dz), go(n_all), co(m),
          Jo(static_cast<size_t>(m) * n_all);
      sub.smooth(z.data(), &F, g.data(), c.data(), J.data());
      oracle.smooth(x.data(), &Fo, go.data(), co.data(), Jo.data());
      EXPECT_EQ(F, Fo);
      EXPECT_EQ(c, co);
      // The derivatives: the free genes' columns of the problem's own.
      for (int k = 0, i = 0; i < n_all; ++i) {
        if (std::any_of(pins.begin(), pins.end(), [i](const auto& q) { return q.gene == i; })) continue;
        EXPECT_EQ(g[k], go[i]) << "gene " << i;
        for (int r = 0; r < m; ++r)
          ASSERT_EQ(J[static_cast<size_t>(r) * dz + k], Jo[static_cast<size_t>(r) * n_all + i])
              << "row " << r << ", gene " << i;
        ++k;
      }
      if (std::isfinite(oracle.fitness(x.data()))) good = z;
    }
    EXPECT_GE(reachable, 5);  // premise: the checks above ran
    ASSERT_FALSE(good.empty()) << "premise: a point with a finite fitness";
    z = good;

    // Counted once, on the base problem and in its log.
    EvaluationLog log(100);
    const EvalCounts before = p.counts();
    {
      LogScope scope(p, log);
      double f;
      std::vector<double> g(sub.dimension()), c(sub.num_constraints()),
          J(static_cast<size_t>(sub.num_constraints()) * sub.dimension());
      sub.fitness(z.data());
      sub.penalized_fitness(z.data());
      sub.fitness_batch({z, z, z}, 1, Problem::BatchKernel::simd);
      sub.smooth(z.data(), &f, nullptr, c.data(), nullptr);
      sub.smooth(z.data(), &f, g.data(), c.data(), J.data());
    }
    EXPECT_EQ(p.counts() - before, (EvalCounts{5, 2, 1, 2, 1}));
    EXPECT_EQ(log.size(), 7);
    // The simd kernel's lanes get the full points.
    const std::vector<double> batch = sub.fitness_batch({z, z}, 1, Problem::BatchKernel::simd);
    const double exact = oracle.fitness(sub.full(z).data());
    for (double b : batch) EXPECT_NEAR(b, exact, 1e-9 * (1 + std::abs(exact)));
  }
  // Bad pins are refused.
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  EXPECT_THROW(PinnedGenes(p, {{9, 0.0}}), std::invalid_argument);
  EXPECT_THROW(PinnedGenes(p, {{0, 0.0}, {0, 0.1}}), std::invalid_argument);
  EXPECT_THROW(PinnedGenes(p, {{7, 0.05}}), std::invalid_argument);  // t1 below 0.1
}

// Verification in continuous time: every answer reported feasible (the
// hybrid's on paper-obstacle, whose answers touch the obstacle; ga>ipopt's
// on both paper scenarios and on a sample of suite instances with
// obstacles) keeps clearance >= -1e-9 m and |tau_i| / tau_i,max <= 1 + the
// torque tolerance at every instant, by the brute-force scan above on a
// grid 100 times finer than the dense one (200,000 samples per segment, the
// clearance by the geometry written here); and verify()'s extremes, refined
// between its samples, are the fine scan's to 1e-9.
TEST(Continuous, NoAnswerReportedFeasibleDipsBetweenTheSamples) {
  struct Case {
    Scenario scenario;
    const char* solver;
    long budget;
  };
  const std::vector<Case> cases = {{*builtin_scenario("paper-obstacle"), "hybrid", 19000},
                                   {*builtin_scenario("paper-obstacle"), "ga>ipopt", 4000},
                                   {*builtin_scenario("paper-free"), "ga>ipopt", 4000},
                                   {suite_instance("obstacles/k1/1"), "ga>ipopt", 4000},
                                   {suite_instance("obstacles/k2/3"), "ga>ipopt", 4000},
                                   {suite_instance("via/m1-obstacle/1"), "ga>ipopt", 4000}};
  int feasible = 0;
  for (const Case& c : cases) {
    const TrajectoryProblem p(c.scenario);
    RunOptions o;
    o.seed = 1;
    o.threads = 1;
    o.budget = c.budget;
    const std::vector<double> x = run_spec(default_registry(), c.solver, p, o).x;
    const Verification v = p.verify(x.data());
    if (!v.feasible) continue;
    ++feasible;
    Scenario fine = c.scenario;
    fine.verify_samples_per_segment = 100 * c.scenario.verify_samples_per_segment;
    validate(fine, "test");
    const TrajectoryProblem q(fine);
    const int n = q.layout().joints;
    double peak = -INFINITY, clearance = INFINITY;
    for (const std::vector<double>& row : scan(q, x.data(), 0).excess) {
      for (int j = 0; j < n; ++j) peak = std::max(peak, 1 + row[j]);
      for (size_t r = n; r < row.size(); ++r)
        clearance = std::min(clearance, c.scenario.clearance_tolerance - row[r]);
    }
    const std::string what = c.scenario.name + " " + c.solver;
    EXPECT_LE(peak, 1 + c.scenario.torque_tolerance) << what;
    if (!c.scenario.obstacles.empty()) {
      EXPECT_GE(clearance, -1e-9) << what;
      EXPECT_NEAR(v.min_clearance, clearance, 1e-9) << what;
    }
    EXPECT_NEAR(v.peak_torque_ratio, peak, 1e-9) << what;
  }
  EXPECT_GE(feasible, 5);
}
