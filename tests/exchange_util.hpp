// Helpers of the tests of the exchange method and its views: a coarse
// scenario, the sampled optimum, a brute-force scan of the dense grid.
#pragma once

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

namespace armplan::testing_util {
namespace fs = std::filesystem;

// paper-obstacle with no clearance margin: its optimum on the 99 criteria
// samples (the paper's) grazes the obstacle between them (by 0.2 mm: the
// first test prints it). `verify` samples per segment for the dense check.
constexpr int kSamples = 50;
inline Scenario coarse(int verify, int rounds) {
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
inline const std::vector<double>& sampled_optimum() {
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

inline double distance_to_segment(Vec2<double> a, Vec2<double> b, double cx, double cy) {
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
inline Grid scan(const TrajectoryProblem& p, const double* x, double torque_slack) {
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
inline Instant at(const TrajectoryProblem& p, const double* x, const ConstraintPoint& pt) {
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

// The points exchange_points(x, exact) adds, against brute-force scans
// with the torque threshold 1 + slack: every torque row's local maximum
// along the dense grid over its threshold (off the criteria samples), at
// that grid sample; every clearance row's true local minimum below the
// tolerance by more than kContinuousClearanceSlack (off the criteria
// samples), by a scan 20 times finer than the dense grid (within a step of
// it), with the midpoints between it and the criteria samples on either
// side; nothing else. Returns how many such maxima and minima there are.
inline int check_added_points(const TrajectoryProblem& p, const std::vector<double>& x, bool exact,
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

}  // namespace armplan::testing_util
