// armplan pareto (src/app/pareto.hpp): the 2-D hypervolume and the
// non-dominated filter against hand-computed cases; the front of paper-free:
// every point re-verified here on the dense grid (and within its deadline),
// pairwise non-dominated, not dominated by NSGA-II's or MOEA/D's points
// beyond a tolerance, and the paper weights' optimum (f = 2 P + t_T, f_ot =
// 0) is where the sweep's own points have their least 2 P + t_T.
#include <gtest/gtest.h>

#include <cmath>

#include "app/pareto.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

using namespace armplan;

TEST(Pareto, HypervolumeAndNonDominatedByHand) {
  // Staircase against (4, 4): 3 x 1 + 2 x 1 + 1 x 1.
  EXPECT_DOUBLE_EQ(hypervolume_2d({{1, 3}, {2, 2}, {3, 1}}, {4, 4}), 6.0);
  // A dominated point and a point beyond the reference add nothing.
  EXPECT_DOUBLE_EQ(hypervolume_2d({{3, 1}, {1, 3}, {2.5, 3.5}, {2, 2}, {5, 0}}, {4, 4}), 6.0);
  EXPECT_DOUBLE_EQ(hypervolume_2d({}, {4, 4}), 0.0);
  EXPECT_DOUBLE_EQ(hypervolume_2d({{0, 0}}, {2, 3}), 6.0);
  EXPECT_EQ(non_dominated({{1, 3}, {2, 2}, {2.5, 3.5}, {3, 1}, {2, 2}, {3, 3}}),
            (std::vector<size_t>{0, 1, 3}));
}

TEST(Pareto, FrontOfPaperFree) {
  const Scenario s = *builtin_scenario("paper-free");
  ParetoOptions o;
  o.points = 7;
  o.population = 32;
  const ParetoResult r = pareto_front(s, o);
  const TrajectoryProblem p(s);
  ASSERT_GE(r.epsilon.size(), 5u);
  auto check_set = [&](const std::vector<FrontPoint>& set, const char* name) {
    for (const FrontPoint& a : set) {
      const Verification v = p.verify(a.x.data());
      const Criteria c = p.criteria(a.x.data());
      EXPECT_TRUE(v.feasible) << name << " t_T " << a.t_T;
      EXPECT_TRUE(a.verified);
      EXPECT_LE(c.t_T, a.deadline * (1 + kDeadlineTolerance)) << name;
      EXPECT_DOUBLE_EQ(c.t_T, a.t_T);
      EXPECT_DOUBLE_EQ(c.f_q + c.f_c, a.path_cost);
      for (const FrontPoint& b : set)
        EXPECT_FALSE(&a != &b && b.t_T <= a.t_T && b.path_cost <= a.path_cost)
            << name << ": (" << b.t_T << ", " << b.path_cost << ") dominates (" << a.t_T << ", "
            << a.path_cost << ")";
    }
  };
  check_set(r.epsilon, "epsilon");
  check_set(r.nsga2, "nsga2");
  check_set(r.moead, "moead");
  // The sweep's ends: the time-optimal point is the fastest of all sets.
  EXPECT_EQ(r.epsilon.front().method, "time-optimal");
  for (const auto* set : {&r.nsga2, &r.moead})
    for (const FrontPoint& q : *set) EXPECT_GE(q.t_T, r.epsilon.front().t_T * (1 - 1e-3));
  // On or below the evolutionary fronts: no NSGA-II or MOEA/D point
  // dominates a sweep point by more than 1% of its path cost.
  for (const auto* set : {&r.nsga2, &r.moead})
    for (const FrontPoint& q : *set)
      for (const FrontPoint& e : r.epsilon)
        EXPECT_FALSE(q.t_T <= e.t_T && q.path_cost < 0.99 * e.path_cost)
            << q.method << " (" << q.t_T << ", " << q.path_cost << ") below the sweep's ("
            << e.t_T << ", " << e.path_cost << ")";
  EXPECT_GE(r.hv_epsilon, r.hv_nsga2);
  EXPECT_GE(r.hv_epsilon, r.hv_moead * 0.99);
  // The paper weights' optimum: f = 2 P + t_T (f_ot = 0) is least there
  // among the sweep's own points (within 0.1%), and the sweep passes near it.
  ASSERT_TRUE(r.weighted.verified);
  const double fw = 2 * r.weighted.path_cost + r.weighted.t_T;
  EXPECT_NEAR(fw, r.weighted.fitness, 1e-6);  // f_ot: excess torque within the tolerance
  double least = INFINITY;
  for (const FrontPoint& e : r.epsilon) {
    if (e.method == "paper-weights") continue;
    least = std::min(least, 2 * e.path_cost + e.t_T);
  }
  EXPECT_GE(least, fw * (1 - 1e-3));
  EXPECT_LE(least, fw * (1 + 5e-3));
  std::printf("front: %zu sweep points (t_T %.4f .. %.4f s), hypervolume %.4f; NSGA-II %.4f, MOEA/D "
              "%.4f at %ld evaluations; paper weights f %.4f, the sweep's least %.4f\n",
              r.epsilon.size(), r.epsilon.front().t_T, r.epsilon.back().t_T, r.hv_epsilon,
              r.hv_nsga2, r.hv_moead, r.evolutionary_evaluations, fw, least);
}
