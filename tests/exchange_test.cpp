// The exchange method for the semi-infinite torque and clearance constraints
// (Problem::exchange, TrajectoryProblem::exchange_points, the rounds in
// Optimizer::minimize): on a constructed case whose sampled optimum fails the
// dense check, the points added are the dense grid's worst ones (checked by a
// brute-force scan written here: link positions by forward kinematics, the
// distance to each link by projection), the added rows are the torque and
// clearance at those instants, their derivatives match central differences,
// every call of a view is charged to its owner, and the re-polished point
// passes the dense check without a margin.
#include <gtest/gtest.h>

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

namespace {

// paper-obstacle with no clearance margin: its optimum on the 99 criteria
// samples (the paper's) grazes the obstacle between them (by 0.2 mm: the
// first test prints it). `verify` samples per segment for the dense check.
constexpr int kSamples = 50;
Scenario coarse(int verify, int rounds) {
  Scenario s = *builtin_scenario("paper-obstacle");
  s.samples_per_segment = kSamples;
  s.verify_samples_per_segment = verify;
  s.clearance_margin = 0;
  s.exchange_rounds = rounds;
  validate(s, "test");
  return s;
}

// The optimum on the criteria samples: NLopt's SLSQP on the smooth form
// (called here, not through a solver of the registry, whose answer would be
// a verified point), from the GA's answer.
const std::vector<double>& sampled_optimum() {
  static const std::vector<double> x = [] {
    // 1e-7 m inside the samples' limit: SLSQP meets its rows to ~1e-10
    // only, and the point is to be feasible at the criteria samples.
    Scenario s = coarse(kSamples, 0);
    s.clearance_margin = 1e-7;
    validate(s, "test");
    const TrajectoryProblem p(s);
    RunOptions o;
    o.seed = 1;
    o.budget = 4000;
    std::vector<double> y = run_spec(default_registry(), "ga", p, o).x;
    const int dim = p.dimension(), m = p.num_constraints();
    nlopt::opt opt(nlopt::LD_SLSQP, dim);
    opt.set_lower_bounds(p.lower());
    opt.set_upper_bounds(p.upper());
    opt.set_min_objective(
        [](unsigned, const double* x, double* g, void* data) {
          double f;
          static_cast<const TrajectoryProblem*>(data)->smooth(x, &f, g, nullptr, nullptr);
          return f;
        },
        const_cast<TrajectoryProblem*>(&p));
    opt.add_inequality_mconstraint(
        [](unsigned, double* c, unsigned, const double* x, double* J, void* data) {
          double f;
          static_cast<const TrajectoryProblem*>(data)->smooth(x, &f, nullptr, c, J);
        },
        const_cast<TrajectoryProblem*>(&p), std::vector<double>(m, 1e-10));
    opt.set_xtol_rel(1e-12);
    opt.set_maxeval(3000);
    double f;
    try {
      opt.optimize(y, f);
    } catch (const nlopt::roundoff_limited&) {
    }
    return y;
  }();
  return x;
}

double distance_to_segment(Vec2<double> a, Vec2<double> b, double cx, double cy) {
  const double ex = b.x - a.x, ey = b.y - a.y;
  const double u = std::clamp(((cx - a.x) * ex + (cy - a.y) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
  return std::hypot(a.x + u * ex - cx, a.y + u * ey - cy);
}

// Brute force: each dense-grid sample's dense-check excess per row (torque
// of each joint, then clearance of each obstacle and link), > 0 failing.
struct Grid {
  std::vector<int> segment, k;
  std::vector<std::vector<double>> excess;  // [sample][row]
};
Grid scan(const TrajectoryProblem& p, const double* x, double torque_slack) {
  const Scenario& s = p.scenario();
  const int n = p.layout().joints, N = s.verify_samples_per_segment;
  Grid g;
  const std::vector<Sample> dense = p.dense_samples(x);
  for (size_t i = 0; i < dense.size(); ++i) {
    const int seg = i < static_cast<size_t>(N) ? 0 : 1 + static_cast<int>((i - N) / (N - 1));
    const int k = seg == 0 ? static_cast<int>(i) : 1 + static_cast<int>((i - N) % (N - 1));
    g.segment.push_back(seg);
    g.k.push_back(k);
    std::vector<double> row;
    for (int j = 0; j < n; ++j)
      row.push_back(std::abs(dense[i].tau[j]) / s.robot.torque_limits[j] - (1 + torque_slack));
    std::vector<Vec2<double>> pts(n);
    forward_kinematics(s.robot, dense[i].q.data(), pts.data());
    for (const Circle& c : s.obstacles) {
      Vec2<double> a{0, 0};
      for (int l = 0; l < n; ++l) {
        row.push_back(s.clearance_tolerance - (distance_to_segment(a, pts[l], c.x, c.y) - c.radius));
        a = pts[l];
      }
    }
    g.excess.push_back(row);
  }
  return g;
}

// Brute force at one instant: each joint's torque and each obstacle and
// link's distance (centre to link), from the trajectory, inverse dynamics
// and the geometry above.
struct Instant {
  std::vector<double> tau, distance;  // distance[obstacle * n + link]
};
Instant at(const TrajectoryProblem& p, const double* x, const ConstraintPoint& pt) {
  const Scenario& s = p.scenario();
  const int n = p.layout().joints;
  const Plan plan = p.plan(x);
  const double t = plan.trajectory->duration(pt.segment) * pt.u;
  std::vector<double> q(n), qd(n), qdd(n);
  Instant out;
  out.tau.resize(n);
  plan.trajectory->evaluate(pt.segment, t, q.data(), qd.data(), qdd.data());
  inverse_dynamics(s.robot, q.data(), qd.data(), qdd.data(), out.tau.data());
  std::vector<Vec2<double>> ends(n);
  forward_kinematics(s.robot, q.data(), ends.data());
  for (const Circle& c : s.obstacles)
    for (int l = 0; l < n; ++l)
      out.distance.push_back(distance_to_segment(l == 0 ? Vec2<double>{0, 0} : ends[l - 1], ends[l], c.x, c.y));
  return out;
}

}  // namespace

// The points exchange_points(x, exact) adds, against brute-force scans
// with the torque threshold 1 + slack: every torque row's local maximum
// along the dense grid over its threshold (off the criteria samples), at
// that grid sample; every clearance row's true local minimum below the
// tolerance by more than kContinuousClearanceSlack (off the criteria
// samples), by a scan 20 times finer than the dense grid (within a step of
// it), with the midpoints between it and the criteria samples on either
// side; nothing else. Returns how many such maxima and minima there are.
int check_added_points(const TrajectoryProblem& p, const std::vector<double>& x, bool exact,
                       double slack) {
  const std::vector<ConstraintPoint> pts = p.exchange_points(x.data(), exact);
  EXPECT_FALSE(pts.empty());
  const int S = p.scenario().samples_per_segment, N = p.scenario().verify_samples_per_segment;
  const int n = p.layout().joints;
  auto off_samples = [&](double u, double step) {
    return std::abs(u - std::round(u * (S - 1)) / (S - 1)) > step;
  };
  auto local_maxima = [&](const Grid& g, int first_row, int end_row, double above, int per_segment) {
    std::vector<std::pair<int, double>> out;  // (segment, u)
    for (size_t i = 1; i + 1 < g.k.size(); ++i) {
      if (g.segment[i - 1] != g.segment[i] || g.segment[i + 1] != g.segment[i]) continue;
      for (int r = first_row; r < end_row; ++r) {
        const double e = g.excess[i][r];
        if (!(e >= g.excess[i - 1][r] && e > g.excess[i + 1][r] && e > above)) continue;
        const double u = static_cast<double>(g.k[i]) / (per_segment - 1);
        if (off_samples(u, 0.5 / (per_segment - 1))) out.push_back({g.segment[i], u});
      }
    }
    return out;
  };
  const Grid dense = scan(p, x.data(), slack);
  const std::vector<std::pair<int, double>> torque = local_maxima(dense, 0, n, 0.0, N);
  Scenario fs = p.scenario();
  fs.verify_samples_per_segment = 20 * N;
  validate(fs, "test");
  const Grid fine = scan(TrajectoryProblem(fs), x.data(), slack);
  const int F = fs.verify_samples_per_segment;
  const std::vector<std::pair<int, double>> clearance =
      local_maxima(fine, n, static_cast<int>(fine.excess[0].size()), kContinuousClearanceSlack, F);
  const double step = 1.0 / (F - 1);
  for (const auto& [seg, u] : torque)
    EXPECT_NE(std::find(pts.begin(), pts.end(), ConstraintPoint{seg, u}), pts.end())
        << "segment " << seg << ": the torque peak at u = " << u << " is not added";
  std::vector<const ConstraintPoint*> centres;
  for (const std::pair<int, double>& m : clearance) {
    const auto it = std::find_if(pts.begin(), pts.end(), [&](const ConstraintPoint& c) {
      return c.segment == m.first && std::abs(c.u - m.second) <= 1.5 * step;
    });
    EXPECT_NE(it, pts.end()) << "segment " << m.first << ": the clearance minimum at u = " << m.second
                             << " is not added";
    if (it != pts.end()) centres.push_back(&*it);
  }
  for (size_t i = 0; i < pts.size(); ++i) {
    const ConstraintPoint& c = pts[i];
    if (i > 0) {
      EXPECT_TRUE(pts[i - 1].segment < c.segment || pts[i - 1].u < c.u) << "in order, once";
    }
    bool ok = std::find(torque.begin(), torque.end(), std::make_pair(c.segment, c.u)) != torque.end();
    for (const ConstraintPoint* m : centres) {
      if (m->segment != c.segment) continue;
      const double ul = std::floor(m->u * (S - 1)) / (S - 1), ur = std::ceil(m->u * (S - 1)) / (S - 1);
      // (on the exchange method's lattice: 64 steps per dense-grid step)
      for (double w : {m->u, 0.5 * (ul + m->u), 0.5 * (m->u + ur)})
        ok = ok || std::abs(c.u - w) <= 0.5 / (64.0 * (N - 1)) + 1e-15;
    }
    EXPECT_TRUE(ok) << "segment " << c.segment << ", u = " << c.u << ": neither a failing extreme nor "
                    << "a midpoint next to one";
  }
  const int found = static_cast<int>(torque.size() + clearance.size());
  EXPECT_GT(found, 0);
  std::printf("%s: %zu points added for %zu torque peaks and %zu clearance minima\n",
              exact ? "exact" : "dense check", pts.size(), torque.size(), clearance.size());
  return found;
}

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
  const std::unique_ptr<Problem> second = view->exchange(x.data(), false);  // nothing new at x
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

// Sharing rows between runs (Problem::with_rows_of, the hybrid): the view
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
  EXPECT_FALSE(both->with_rows_of({loose.get()}, {}, 0));  // nothing new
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
  const Problem::Retimed r = q.within_limits(opt.data(), 1.1);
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
  const Problem::Retimed same = q.within_limits(r.x.data(), 1.1);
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

// Problem::tightened (TrajectoryProblem: the torque limits 3e-5 tighter, for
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
  const std::unique_ptr<Problem> round = view->exchange(x.data(), true);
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
    const std::vector<Problem::Pin> pins = p.collapsed_start();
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
