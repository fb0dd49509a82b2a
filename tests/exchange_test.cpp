// The exchange method for the semi-infinite torque and clearance constraints
// (SemiInfinite::exchange, TrajectoryProblem::exchange_points, the rounds in
// Optimizer::minimize): on a constructed case whose sampled optimum fails the
// dense check, the points added are the dense grid's worst ones (checked by a
// brute-force scan written here: link positions by forward kinematics, the
// distance to each link by projection), the added rows are the torque and
// clearance at those instants, their derivatives match central differences,
// every call of a view is charged to its owner, and the re-polished point
// passes the dense check without a margin.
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

TEST(Exchange, AddedPointsAreTheTrueWorstInstantsAndTheirMidpoints) {
  const TrajectoryProblem p(coarse(2000, 10));
  const std::vector<double>& x = sampled_optimum();
  const Verification v = p.verify(x.data());
  ASSERT_FALSE(v.feasible) << "the construction: the sampled optimum must fail the dense check "
                           << v.peak_torque_ratio << " " << v.min_clearance;
  std::printf("sampled optimum: peak torque ratio %.4f, clearance %.4f m\n", v.peak_torque_ratio,
              v.min_clearance);
  const int loose = check_added_points(p, x, false, p.scenario().torque_tolerance);
  // Exact: where a limit is exceeded by more than a solver's precision, a
  // superset (this point's peak ratio is within the check's tolerance).
  const int exact = check_added_points(p, x, true, kExchangeTorqueSlack);
  EXPECT_GT(exact, loose);
  const std::vector<ConstraintPoint> a = p.exchange_points(x.data(), false),
                                     b = p.exchange_points(x.data(), true);
  for (const ConstraintPoint& c : a)
    EXPECT_NE(std::find(b.begin(), b.end(), c), b.end()) << c.segment << " " << c.u;
}

TEST(Exchange, ViewRowsAreTheInstantsTorqueAndClearance) {
  const TrajectoryProblem p(coarse(2000, 10));
  const std::vector<double>& x = sampled_optimum();
  const std::unique_ptr<Problem> view = p.exchange(x.data(), false);
  ASSERT_TRUE(view);
  const auto* tv = dynamic_cast<const TrajectoryProblem*>(view.get());
  ASSERT_TRUE(tv);
  EXPECT_EQ(tv->exchange_round(), 1);
  const std::vector<ConstraintPoint>& pts = tv->added_points();
  EXPECT_EQ(pts, p.exchange_points(x.data()));
  const int base = p.num_constraints(), n = p.layout().joints;
  const int per = p.constraint_layout().per_sample();
  ASSERT_EQ(view->num_constraints(), base + static_cast<int>(pts.size()) * per);
  // Values: the base rows' torque unchanged, their clearance with the
  // view's margin (kExchangeClearanceMargin); the added rows at their
  // instants, from the trajectory, inverse dynamics and the geometry
  // written here (torque ratio^2 - 1 and 1 - d^2 / (r + margin)^2).
  double f0, f1;
  std::vector<double> c0(base), c1(view->num_constraints());
  p.smooth(x.data(), &f0, nullptr, c0.data(), nullptr);
  view->smooth(x.data(), &f1, nullptr, c1.data(), nullptr);
  EXPECT_EQ(f0, f1);
  const Scenario& s = p.scenario();
  EXPECT_EQ(tv->scenario().clearance_margin, s.clearance_margin + kExchangeClearanceMargin);
  const ConstraintLayout rows = p.constraint_layout();
  for (int r = 0; r < base; ++r) {
    const ConstraintLayout::Row row = rows.describe(r);
    if (row.block != ConstraintLayout::Block::clearance) {
      EXPECT_EQ(c0[r], c1[r]) << r;
      continue;
    }
    const double R = s.obstacles[row.obstacle].radius, M = R + kExchangeClearanceMargin;
    const double d2 = (1 - c0[r]) * R * R;  // the base row's distance
    EXPECT_NEAR(c1[r], 1 - d2 / (M * M), 1e-12) << r;
  }
  for (size_t j = 0; j < pts.size(); ++j) {
    const Instant in = at(p, x.data(), pts[j]);
    for (int r = 0; r < per; ++r) {
      double expect;
      if (r < n) {
        const double ratio = in.tau[r] / s.robot.torque_limits[r];
        expect = ratio * ratio - 1;
      } else {
        const double d = in.distance[r - n], M = s.obstacles[(r - n) / n].radius + kExchangeClearanceMargin;
        expect = 1 - d * d / (M * M);
      }
      EXPECT_NEAR(c1[base + j * per + r], expect, 1e-9) << "point " << j << ", row " << r;
    }
  }
  // Derivatives of the added rows: five-point central differences.
  const int dim = p.dimension(), m = view->num_constraints();
  std::vector<double> grad(dim), J(static_cast<size_t>(m) * dim);
  double f;
  view->smooth(x.data(), &f, grad.data(), c1.data(), J.data());
  for (int i = 0; i < dim; ++i) {
    const double h = 1e-4 * std::max(1.0, std::abs(x[i]));
    std::vector<std::vector<double>> c(4, std::vector<double>(m));
    const double steps[4] = {-2, -1, 1, 2};
    for (int q = 0; q < 4; ++q) {
      std::vector<double> y = x;
      y[i] += steps[q] * h;
      double fy;
      view->smooth(y.data(), &fy, nullptr, c[q].data(), nullptr);
    }
    for (int r = base; r < m; ++r) {
      const double fd = (c[0][r] - 8 * c[1][r] + 8 * c[2][r] - c[3][r]) / (12 * h);
      double scale = 1;
      for (int jj = 0; jj < dim; ++jj) scale = std::max(scale, std::abs(J[static_cast<size_t>(r) * dim + jj]));
      EXPECT_NEAR(J[static_cast<size_t>(r) * dim + i], fd, 1e-6 * scale) << "row " << r << ", gene " << i;
    }
  }
}

TEST(Exchange, EveryCallOfAViewIsChargedToItsOwner) {
  const TrajectoryProblem p(coarse(2000, 10));
  const std::vector<double>& x = sampled_optimum();
  const std::unique_ptr<Problem> view = p.exchange(x.data(), false);
  ASSERT_TRUE(view);
  const std::unique_ptr<Problem> second =
      capability<SemiInfinite>(*view)->exchange(x.data(), false);  // nothing new at x
  EXPECT_FALSE(second);
  EvaluationLog log(100);
  const EvalCounts before = p.counts();
  {
    LogScope scope(p, log);
    double f;
    std::vector<double> g(p.dimension()), c(view->num_constraints()),
        J(static_cast<size_t>(view->num_constraints()) * p.dimension());
    view->fitness(x.data());
    view->penalized_fitness(x.data());
    view->fitness_batch({x, x}, 1);
    view->smooth(x.data(), &f, nullptr, c.data(), nullptr);
    view->smooth(x.data(), &f, g.data(), c.data(), J.data());
  }
  const EvalCounts d = p.counts() - before;
  EXPECT_EQ(d, (EvalCounts{4, 2, 1, 2, 1}));
  EXPECT_EQ(log.size(), 6);
}

// The re-polish: Ipopt from the sampled optimum on the problem with the
// dense check ends on a point that passes it, with no clearance margin,
// close to the sampled optimum's fitness; without the exchange method (0
// rounds) the same polish keeps its start.
TEST(Exchange, RepolishPassesTheDenseCheckWithoutAMargin) {
  const std::vector<double>& x = sampled_optimum();
  const TrajectoryProblem p(coarse(2000, 10));
  const double f_sampled = p.criteria(x.data()).fitness;
  RunOptions o;
  o.x0 = x;
  o.budget = 3000;
  const Result r = run_spec(default_registry(), "ipopt", p, o);
  const Verification v = p.verify(r.x.data());
  EXPECT_TRUE(v.feasible) << r.message;
  EXPECT_GE(v.min_clearance, 0.0);
  // The limits themselves, not only within the dense check's tolerance
  // (the exact rounds), by a scan of the grid written here.
  EXPECT_LE(v.peak_torque_ratio, 1 + kExchangeTorqueSlack);
  const Grid g = scan(p, r.x.data(), kExchangeTorqueSlack);
  for (const std::vector<double>& row : g.excess)
    for (double e : row) EXPECT_LE(e, 0.0);
  EXPECT_GE(r.exchange.exact_rounds, 1) << r.message;
  EXPECT_GT(r.exchange.rows_added, 0);
  EXPECT_NEAR(r.f, f_sampled, 0.03 * f_sampled) << r.message;
  EXPECT_EQ(r.calls.total(), r.evaluations.fitness + r.evaluations.objective);
  EXPECT_LE(r.calls.total(), o.budget + 50);
  std::printf("sampled optimum %.4f (fails the dense check) -> %.4f verified: %s\n", f_sampled,
              r.f, r.message.c_str());

  const TrajectoryProblem off(coarse(2000, 0));
  const Result r0 = run_spec(default_registry(), "ipopt", off, o);
  EXPECT_EQ(r0.exchange.rounds, 0);

  // Without the exact rounds (RunOptions::exact_limits, the hybrid's
  // screening runs): the rounds stop once the dense check passes.
  RunOptions screen = o;
  screen.exact_limits = false;
  const Result rs = run_spec(default_registry(), "ipopt", p, screen);
  EXPECT_TRUE(p.verify(rs.x.data()).feasible) << rs.message;
  EXPECT_TRUE(rs.exchange.passed) << rs.message;
  EXPECT_GE(rs.exchange.rounds, 1);
  EXPECT_EQ(rs.exchange.exact_rounds, 0) << rs.message;
  EXPECT_LT(rs.calls.total(), r.calls.total());
}

// Sharing rows between runs (SemiInfinite::with_rows_of, the hybrid): the view
// made of other views has the union of their points, its rounds start at 0
// again, its rows are those views' rows at the same instants, and a run on
// it nested in a run on the problem (its exchange rounds included) is
// counted once by every log and counter: the nested run's, the outer run's
// and the problem's.
TEST(Exchange, SharedRowsAreTheUnionAndEveryCallIsCountedOnce) {
  const TrajectoryProblem p(coarse(2000, 10));
  const std::vector<double>& x = sampled_optimum();
  const std::unique_ptr<Problem> loose = p.exchange(x.data(), false), exact = p.exchange(x.data(), true);
  ASSERT_TRUE(loose && exact);
  const std::unique_ptr<Problem> both = p.with_rows_of({loose.get(), exact.get()}, {}, 0);
  ASSERT_TRUE(both);
  const auto* tb = dynamic_cast<const TrajectoryProblem*>(both.get());
  ASSERT_TRUE(tb);
  EXPECT_EQ(tb->exchange_round(), 0);
  std::vector<ConstraintPoint> a = p.exchange_points(x.data(), false), b = p.exchange_points(x.data(), true);
  auto key = [](const ConstraintPoint& c) { return std::make_pair(c.segment, c.u); };
  std::set<std::pair<int, double>> want, got;
  for (const auto& c : a) want.insert(key(c));
  for (const auto& c : b) want.insert(key(c));
  for (const auto& c : tb->added_points()) got.insert(key(c));
  EXPECT_EQ(got, want);
  EXPECT_EQ(tb->added_points().size(), want.size());  // no point twice
  const int base = p.num_constraints(), per = p.constraint_layout().per_sample();
  ASSERT_EQ(both->num_constraints(), base + static_cast<int>(want.size()) * per);
  // Its rows are the exact view's rows at the same instants.
  const auto* te = dynamic_cast<const TrajectoryProblem*>(exact.get());
  double f;
  std::vector<double> cb(both->num_constraints()), ce(exact->num_constraints());
  both->smooth(x.data(), &f, nullptr, cb.data(), nullptr);
  exact->smooth(x.data(), &f, nullptr, ce.data(), nullptr);
  for (size_t j = 0; j < tb->added_points().size(); ++j) {
    const auto& pts = te->added_points();
    const size_t i = std::find(pts.begin(), pts.end(), tb->added_points()[j]) - pts.begin();
    ASSERT_LT(i, pts.size());  // the exact points contain the loose ones
    for (int r = 0; r < per; ++r) EXPECT_EQ(cb[base + j * per + r], ce[base + i * per + r]);
  }
  EXPECT_FALSE(capability<SemiInfinite>(*both)->with_rows_of({loose.get()}, {}, 0));  // nothing new
  EXPECT_FALSE(p.with_rows_of({}, {}, 0));
  const TrajectoryProblem other(coarse(2000, 10));
  EXPECT_THROW(other.with_rows_of({loose.get()}, {}, 0), std::logic_error);
  // A run on the loose rows from x, nested in a log on p: the exact rounds
  // add the rest (views of `shared`, charged to it and so to p).
  const std::unique_ptr<Problem> shared = p.with_rows_of({loose.get()}, {}, 0);
  ASSERT_TRUE(shared);
  EvaluationLog outer(10000);
  const EvalCounts p0 = p.counts(), s0 = shared->counts();
  Result r1, r2;
  {
    LogScope scope(p, outer);
    RunOptions o;
    o.x0 = x;
    o.budget = 600;
    r1 = run_spec(default_registry(), "nlopt:LD_SLSQP", *shared, o);
    r2 = run_spec(default_registry(), "nlopt:LD_SLSQP", *shared, o);
  }
  EXPECT_GE(r1.exchange.exact_rounds, 1) << r1.message;
  ASSERT_TRUE(r1.view);
  const auto* tv = dynamic_cast<const TrajectoryProblem*>(r1.view.get());
  ASSERT_TRUE(tv);
  for (const ConstraintPoint& c : dynamic_cast<const TrajectoryProblem&>(*shared).added_points())
    EXPECT_NE(std::find(tv->added_points().begin(), tv->added_points().end(), c),
              tv->added_points().end());
  EXPECT_LE(r1.calls.total(), 600 + 50);
  const EvalCounts dp = p.counts() - p0, ds = shared->counts() - s0;
  EXPECT_EQ(dp, ds);
  EXPECT_EQ(dp, r1.evaluations + r2.evaluations);
  EXPECT_EQ(outer.size(), r1.calls.total() + r2.calls.total());
  EXPECT_EQ(outer.size(), dp.fitness + dp.objective);
  // The nested runs' logs nest in the outer one (LogScope on a view): their
  // scoring is measurement the outer run's time leaves out.
  EXPECT_GT(outer.measurement_seconds(), 0.0);
  // (Its own calls below are counted too: after the counts' checks.)
  // Dropping the inactive rows: with the run's answer as the near point, a
  // point of its view is kept iff one of its rows (the view's own values
  // there) is >= -within.
  {
    const auto& pts = tv->added_points();
    std::vector<double> cv(r1.view->num_constraints());
    double fv;
    r1.view->smooth(r1.x.data(), &fv, nullptr, cv.data(), nullptr);
    size_t some = 0;
    for (double within : {0.0, 1e-3, 0.05, 0.5, 1e3}) {
      const std::unique_ptr<Problem> near = p.with_rows_of({r1.view.get()}, {r1.x.data()}, within);
      std::set<std::pair<int, double>> expect, kept;
      for (size_t i = 0; i < pts.size(); ++i) {
        bool active = false;
        for (int r = 0; r < per; ++r) active = active || cv[base + i * per + r] >= -within;
        if (active) expect.insert(key(pts[i]));
      }
      if (near)
        for (const auto& c : dynamic_cast<const TrajectoryProblem&>(*near).added_points())
          kept.insert(key(c));
      EXPECT_EQ(kept, expect) << within;
      EXPECT_EQ(!near, expect.empty()) << within;
      if (!expect.empty() && expect.size() < pts.size()) ++some;
      if (within == 1e3) {
        EXPECT_EQ(kept.size(), pts.size());  // every row is >= -1e3
      }
    }
    EXPECT_GT(some, 0u) << "no threshold between none and all of " << pts.size() << " points";
  }
  std::printf("shared rows: %zu points, the run from x: %s\n", tb->added_points().size(),
              r1.message.c_str());
}
