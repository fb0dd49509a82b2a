// Chains and the Ipopt polish: budgets split between stages, the polish of
// the K best candidates, Ipopt's Hessian options against L-BFGS.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <map>
#include <tuple>

#include "optimizers/smooth_tools.hpp"
#include "util/clock.hpp"
#include "armplan/core/evaluation_log.hpp"

#include "armplan/solvers/solvers.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/optimizers/chain.hpp"
#include "armplan/optimizers/hybrid.hpp"
#include "armplan/solution/solution.hpp"
#include "optimizers/hybrid_solver.hpp"
#include "solvers/ipopt/ipopt_solver.hpp"
#include "core/pinned_genes.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"
#include "solver_util.hpp"

using namespace armplan;
using armplan::testing_util::DiskRosenbrock;
using armplan::testing_util::solve;

TEST(Chain, BudgetSplitAndStageBudgets) {
  const auto st = parse_chain("ga:16200>ipopt:2000", default_registry());
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0].budget, 16200);
  EXPECT_EQ(st[1].budget, 2000);
  EXPECT_EQ(parse_chain("nlopt:LN_SBPLX", default_registry())[0].budget, 0);
  // --budget 10000 with no stage budgets: ga 90%, ipopt 10%.
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  RunOptions o;
  o.budget = 10000;
  o.threads = 2;
  const Result r = run_spec(default_registry(), "ga>ipopt", p, o);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0].budget, 9000);
  EXPECT_EQ(r.stages[0].evaluations.fitness, 9000);
  EXPECT_EQ(r.stages[1].budget, 1000);
  EXPECT_LE(r.f, r.stages[0].f);
}

// The flagship: the GA's best polished by Ipopt, 5 seeds per scenario.
// The Lagrangian's Hessian by differences of exact gradients against the
// closed form of DiskRosenbrock: w [[2 - 400 (y - x^2) + 800 x^2, -400 x],
// [-400 x, 200]] + 2 lambda I; 2n = 4 derivative calls, counted.
TEST(LagrangianHessian, DifferencesOfGradientsMatchTheClosedForm) {
  const DiskRosenbrock p;
  for (const auto& [x, y, w, lambda] : std::vector<std::tuple<double, double, double, double>>{
           {0.3, -0.7, 1.0, 0.0}, {1.2, 0.9, 0.5, 3.0}, {-1.1, 1.4, 2.0, 0.25}}) {
    const double pt[2] = {x, y}, lam[1] = {lambda};
    const EvalCounts before = p.counts();
    const std::vector<double> H = lagrangian_hessian(p, pt, w, lam);
    EXPECT_EQ((p.counts() - before).jacobian, 4);
    const double exact[4] = {w * (2 - 400 * (y - x * x) + 800 * x * x) + 2 * lambda, w * (-400 * x),
                             w * (-400 * x), w * 200 + 2 * lambda};
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(H[k], exact[k], 1e-6 * std::max(1.0, std::abs(exact[k]))) << k << " at " << x << ", " << y;
  }
}

// Ipopt's Hessians besides L-BFGS: hessian=differences (central differences
// of exact gradients) and hessian=bfgs (a dense damped BFGS update from the
// iterates' gradients). Each reaches the optimum of
// DiskRosenbrock, asks the derivative calls it should (differences: every
// iteration's 2n = 4 besides the objective's; bfgs: none beyond Ipopt's own
// iterations, at most one per iteration, as L-BFGS), and on paper-obstacle
// from the GA's best gives a verified polish as good as the L-BFGS one (same
// basin, 1e-7).
// Options for a polish from the GA's best of `seed` (its default budget).
static RunOptions polish_of_ga(const Problem& p, std::uint64_t seed) {
  RunOptions ga;
  ga.seed = seed;
  RunOptions polish;
  polish.x0 = run_spec(default_registry(), "ga", p, ga).x;
  return polish;
}

// paper-obstacle as these Hessians were measured on (benchmarks/README.md): the
// smooth form with its former 5 mm clearance margin and no exchange method,
// so that one Ipopt solve is the whole run (the exchange rounds' own tests:
// tests/exchange_test.cpp).
static Scenario one_polish_obstacle() {
  Scenario s = *builtin_scenario("paper-obstacle");
  s.clearance_margin = 0.005;
  s.exchange_rounds = 0;
  validate(s, "test");
  return s;
}

// The Ipopt run's record (Result::report).
static const IpoptRecord& ipopt_record(const Result& r) {
  const auto* rec = dynamic_cast<const IpoptRecord*>(r.report.get());
  if (!rec || rec->solves.empty()) throw std::logic_error("not an Ipopt run's result: " + r.solver);
  return *rec;
}
static long iterations_of(const Result& r) { return ipopt_record(r).solves.back().iterations; }

static void check_ipopt_hessian(const std::string& hessian) {
  SCOPED_TRACE("hessian=" + hessian);
  const DiskRosenbrock d;
  RunOptions o;
  o.budget = 2000;
  o.x0 = std::vector<double>{-1.0, 0.5};
  const Result r = run_spec(default_registry(), "ipopt", d, o, {{"hessian", hessian}});
  // The contract's tolerance for Ipopt (the optimum is on the disk's edge,
  // which the interior point approaches from inside).
  EXPECT_LT(r.f, 1e-5) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-3);
  EXPECT_NEAR(r.x[1], 1.0, 1e-3);
  EXPECT_LE(r.x[0] * r.x[0] + r.x[1] * r.x[1], 2 + 1e-9);
  const Result plain = run_spec(default_registry(), "ipopt", d, o, {{"hessian", "lbfgs"}});
  EXPECT_LT(plain.evaluations.jacobian, 4 * iterations_of(plain)) << plain.message;
  if (hessian == "differences") {
    EXPECT_GE(r.evaluations.jacobian, 4 * iterations_of(r)) << r.message;
  }
  if (hessian == "bfgs") {
    EXPECT_LE(r.evaluations.jacobian, iterations_of(r) + 1) << r.message;
  }
  const TrajectoryProblem p(one_polish_obstacle());
  const RunOptions polish = polish_of_ga(p, 1);
  const Result lbfgs = run_spec(default_registry(), "ipopt", p, polish, {{"hessian", "lbfgs"}});
  const Result other = run_spec(default_registry(), "ipopt", p, polish, {{"hessian", hessian}});
  EXPECT_TRUE(p.verify(other.x.data()).feasible);
  EXPECT_LE(other.f, lbfgs.f + 1e-7) << other.message;
  if (hessian == "bfgs") {
    EXPECT_LE(other.evaluations.jacobian, iterations_of(other) + 1);
  }
}

TEST(Ipopt, HessianByDifferencesReachesTheSameOptima) { check_ipopt_hessian("differences"); }

TEST(Ipopt, DenseBfgsHessianReachesTheSameOptimaWithoutExtraCalls) { check_ipopt_hessian("bfgs"); }

// hessian=auto: the dense BFGS on a quarter of the budget, then L-BFGS from
// the same start where BFGS ends unsolved or without a verified improvement.
// Oracles: the runs of the two Hessians alone. From the GA's best on
// paper-obstacle BFGS solves it: auto is that run, bit for bit, with no L-BFGS
// run. From 40% of the way between the lower and upper bounds BFGS ends
// unsolved in its 500 calls and L-BFGS alone solves it in about 500
// (measured): auto's answer is the L-BFGS run's, bit for bit (Ipopt is
// deterministic and the L-BFGS run ends before the budget), at the cost of
// both runs.
TEST(Ipopt, AutoHessianFallsBackToLbfgsWhereBfgsFails) {
  const TrajectoryProblem p(one_polish_obstacle());
  const RunOptions polish = polish_of_ga(p, 1);
  const Result bfgs = run_spec(default_registry(), "ipopt", p, polish, {{"hessian", "bfgs"}});
  const Result autoh = run_spec(default_registry(), "ipopt", p, polish, {{"hessian", "auto"}});
  EXPECT_EQ(autoh.x, bfgs.x) << autoh.message;
  EXPECT_EQ(autoh.calls.total(), bfgs.calls.total());
  ASSERT_EQ(ipopt_record(autoh).solves.size(), 1u) << "no L-BFGS solve";
  EXPECT_EQ(ipopt_record(autoh).solves[0].hessian, "bfgs");

  RunOptions from;
  from.budget = 2000;
  from.x0.emplace(p.dimension());
  for (int i = 0; i < p.dimension(); ++i)
    (*from.x0)[i] = p.lower()[i] + 0.4 * (p.upper()[i] - p.lower()[i]);
  const Result lbfgs = run_spec(default_registry(), "ipopt", p, from, {{"hessian", "lbfgs"}});
  const Result fallback = run_spec(default_registry(), "ipopt", p, from, {{"hessian", "auto"}});
  const IpoptRecord& solves = ipopt_record(fallback);
  ASSERT_EQ(solves.solves.size(), 2u) << fallback.message;
  EXPECT_EQ(solves.solves[0].hessian, "bfgs");
  EXPECT_EQ(solves.solves[0].status, "User_Requested_Stop");
  EXPECT_EQ(solves.solves[1].hessian, "lbfgs");
  EXPECT_EQ(solves.solves[1].status, "Solve_Succeeded");
  EXPECT_EQ(solves.kept, 1);
  EXPECT_EQ(fallback.x, lbfgs.x) << fallback.message;
  EXPECT_TRUE(p.verify(fallback.x.data()).feasible) << fallback.message;
  // Both runs counted: the L-BFGS run's calls after at most 500 (+ a last
  // iteration's) of BFGS; the start's fitness call is counted once.
  EXPECT_GT(fallback.calls.total(), lbfgs.calls.total());
  EXPECT_LE(fallback.calls.total(), lbfgs.calls.total() + 500 + 20);
  EXPECT_LE(fallback.calls.total(), 2000 + 20);
}

TEST(Chain, GaThenIpoptBeatsGaAndPaper) {
  const std::map<std::string, double> paper = {{"paper-free", 13.14}, {"paper-obstacle", 25.63}};
  for (const auto& [scenario, table1] : paper) {
    const TrajectoryProblem p(*builtin_scenario(scenario));
    std::vector<double> polished;
    // 5 seeds on paper-free; 3 on paper-obstacle, whose polish takes the
    // exchange method's rounds (4-5 s a run).
    const std::uint64_t seeds = scenario == "paper-free" ? 5 : 3;
    for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
      RunOptions o;
      o.seed = seed;
      o.threads = 2;
      const Result r = run_spec(default_registry(), "ga>ipopt", p, o);
      ASSERT_EQ(r.stages.size(), 2u);
      const double ga = r.stages[0].f;
      EXPECT_LT(r.f, ga) << scenario << " seed " << seed << ": " << r.stages[1].message;
      EXPECT_EQ(r.f, p.criteria(r.x.data()).fitness);
      const Verification v = p.verify(r.x.data());
      EXPECT_TRUE(v.feasible) << scenario << " seed " << seed << ": peak " << v.peak_torque_ratio
                              << ", clearance " << v.min_clearance;
      polished.push_back(r.f);
      std::printf("%s seed %d: ga %.4f -> ga>ipopt %.4f (peak %.5f, clearance %.4f)\n",
                  scenario.c_str(), int(seed), ga, r.f, v.peak_torque_ratio, v.min_clearance);
    }
    std::sort(polished.begin(), polished.end());
    EXPECT_LT(polished[polished.size() / 2], table1) << scenario;  // the median
  }
}

// CMA-ES lands on a trajectory that grazes the obstacle between samples;
// Ipopt's polish with the clearance margin turns it into a verified one.
TEST(Chain, PolishRepairsAnUnverifiedStart) {
  const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  RunOptions o;
  o.seed = 1;
  const Result r = run_spec(default_registry(), "pagmo:cmaes>ipopt", p, o);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_FALSE(p.verify(r.stages[0].x.data()).feasible);
  EXPECT_TRUE(p.verify(r.x.data()).feasible) << r.stages[1].message;
  EXPECT_GE(p.verify(r.x.data()).min_clearance, 0.0);
}

// --polish-top K: the local stage runs from each of the GA's K best distinct
// candidates with a K-th of its budget, and keeps the best of them (verified
// first, then paper fitness).
TEST(Chain, PolishTopRunsFromEachCandidateAndKeepsTheBest) {
  const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  RunOptions o;
  o.seed = 2;
  o.budget = 6000;
  o.polish_top = 3;
  const Result r = run_spec(default_registry(), "ga>ipopt", p, o);
  ASSERT_EQ(r.stages.size(), 2u);
  const Result& ga = r.stages[0];
  const Result& polish = r.stages[1];
  ASSERT_GE(ga.candidates.size(), 3u);
  ASSERT_EQ(polish.stages.size(), 3u);
  EXPECT_EQ(polish.budget, 600);
  long calls = 0;
  for (const Result& one : polish.stages) {
    EXPECT_EQ(one.budget, 200);
    calls += one.calls.total();
  }
  EXPECT_EQ(polish.calls.total(), calls);
  // The kept point is the best verified one of the three.
  double best = INFINITY;
  for (const Result& one : polish.stages)
    if (p.verify(one.x.data()).feasible) best = std::min(best, one.f);
  ASSERT_TRUE(std::isfinite(best));
  EXPECT_EQ(polish.f, best);
  EXPECT_EQ(r.f, std::min(best, ga.f));
  EXPECT_TRUE(p.verify(r.x.data()).feasible);
}
