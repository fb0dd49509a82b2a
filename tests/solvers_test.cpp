// The solver contract, over every registered solver: the optimum of a small
// constrained problem with a known solution, finite and reproducible results
// with exact evaluation counts on paper-free, exceptions from inside
// callbacks surfacing as errors; and the flagship chain ga>ipopt.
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

namespace {

std::vector<std::string> solver_names() {
  std::vector<std::string> out;
  for (const auto& l : default_registry().list()) out.push_back(l.name);
  return out;
}

std::string test_name(const testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

// Gap to the optimum f* = 0 that a method of each kind must close in 8,000
// evaluations (from f ~ 100 at a random point): methods that refine along the
// curved valley (gradient, local derivative-free, DE, CMA-ES, xNES, PSO,
// ISRES, DIRECT, CRS, MLSL) to 1e-5; ant colony to 1e-3; and to 0.1 the
// methods that only recombine and reset genes (the paper's GA, pagmo's SGA,
// NLopt's ESCH) and random sampling, which reach the valley but do not
// travel along it.
double tolerance(const std::string& s) {
  if (s == "ga" || s == "random" || s == "pagmo:sga" || s == "nlopt:GN_ESCH") return 0.1;
  if (s == "pagmo:gaco") return 1e-3;
  return 1e-5;
}

class SolverContract : public testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(SolverContract, ReachesKnownOptimum) {
  const DiskRosenbrock p;
  const Result r = solve(GetParam(), p, 8000, 1);
  ASSERT_EQ(r.x.size(), 2u);
  EXPECT_TRUE(std::isfinite(r.f)) << r.message;
  EXPECT_LE(r.x[0] * r.x[0] + r.x[1] * r.x[1], 2 + 1e-9);
  EXPECT_LT(r.f, tolerance(GetParam())) << GetParam() << ": " << r.message << " x = (" << r.x[0]
                                        << ", " << r.x[1] << ")";
  std::printf("%-22s f = %.3g at (%.6f, %.6f)  [%s]\n", GetParam().c_str(), r.f, r.x[0], r.x[1],
              r.message.c_str());
}

TEST_P(SolverContract, PaperFreeFiniteCountedReproducible) {
  const TrajectoryProblem p1(*builtin_scenario("paper-free"));
  const Result a = solve(GetParam(), p1, 1500, 3);
  ASSERT_EQ(static_cast<int>(a.x.size()), p1.dimension());
  EXPECT_TRUE(std::isfinite(a.f)) << GetParam() << ": " << a.message;
  EXPECT_EQ(a.f, p1.criteria(a.x.data()).fitness);  // f is the paper fitness of x
  for (int i = 0; i < p1.dimension(); ++i) {
    EXPECT_GE(a.x[i], p1.lower()[i]);
    EXPECT_LE(a.x[i], p1.upper()[i]);
  }
  // The budget bounds the calls of the run (the log's count; LogIsTheRecord
  // checks it against the problem's counters): BudgetIsAHardLimit.
  EXPECT_GT(a.calls.total(), 0);
  EXPECT_LE(a.calls.total(), 1500) << GetParam();
  // History: best-so-far never rises and ends at f (or above, for points it
  // did not see as fitness).
  for (size_t k = 1; k < a.history.size(); ++k) EXPECT_LE(a.history[k].best, a.history[k - 1].best);
  // Same seed, same result.
  const TrajectoryProblem p2(*builtin_scenario("paper-free"));
  const Result b = solve(GetParam(), p2, 1500, 3);
  EXPECT_EQ(a.x, b.x) << GetParam();
  EXPECT_EQ(a.f, b.f);
}

TEST_P(SolverContract, ExceptionInsideCallbackSurfaces) {
  const DiskRosenbrock p(true);
  try {
    solve(GetParam(), p, 200, 1, std::vector<double>{0.5, 0.5});
    FAIL() << GetParam() << " swallowed the exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("boom from inside"), std::string::npos) << e.what();
  }
}

// The run's counts and history are the problem's own record: an outer log
// and the problem's atomic counters saw the same calls, and the history is
// the running minimum of the logged values, recomputed here call by call.
TEST_P(SolverContract, LogIsTheRecord) {
  const DiskRosenbrock p;
  EvaluationLog outer;
  Result r;
  {
    LogScope scope(p, outer);
    r = solve(GetParam(), p, 3000, 2);
  }
  outer.finalize();
  const CallCounts k = outer.counts();
  const EvalCounts c = p.counts();
  EXPECT_EQ(k.fitness + k.penalized, c.fitness) << GetParam();
  EXPECT_EQ(k.smooth_value + k.smooth_derivatives, c.objective) << GetParam();
  EXPECT_GE(k.smooth_derivatives, std::max(c.gradient, c.jacobian));
  EXPECT_LE(k.smooth_derivatives, c.gradient + c.jacobian);
  EXPECT_EQ(r.calls, k);
  EXPECT_EQ(r.evaluations, c);
  const std::vector<LoggedCall> logged = outer.calls();
  ASSERT_EQ(static_cast<long>(logged.size()), k.total());
  // Best-so-far at every call k equals the minimum of the first k values.
  std::vector<HistoryPoint> expected;
  double best = INFINITY;
  CallCounts running;
  for (size_t i = 0; i < logged.size(); ++i) {
    const LoggedCall& call = logged[i];
    running.add(call.kind);
    if (call.score.fitness < best) {
      best = call.score.fitness;
      expected.push_back({static_cast<long>(i + 1), best, call.score.feasible, running});
    }
  }
  EXPECT_EQ(r.history, expected) << GetParam();
  size_t h = 0;
  double min_k = INFINITY;
  for (size_t i = 0; i < logged.size(); ++i) {
    min_k = std::min(min_k, logged[i].score.fitness);
    while (h < r.history.size() && r.history[h].evaluations <= static_cast<long>(i + 1)) ++h;
    const double logged = h == 0 ? INFINITY : r.history[h - 1].best;
    ASSERT_EQ(logged, min_k) << GetParam() << " at call " << i + 1;
  }
  // The answer's f is its paper fitness, scored without a counted call.
  EXPECT_EQ(r.f, (r.x[0] * r.x[0] + r.x[1] * r.x[1] <= 2 + 1e-9)
                     ? (1 - r.x[0]) * (1 - r.x[0]) +
                           100 * (r.x[1] - r.x[0] * r.x[0]) * (r.x[1] - r.x[0] * r.x[0])
                     : INFINITY);
  EXPECT_GE(r.wall_time_s, 0.0);
  EXPECT_GE(r.cpu_time_s, 0.0);
}

// The one definition of success, on a hand-built log whose lowest points
// fail the dense verification: f(x) = x, feasible at the fitness' samples
// everywhere, verified only for x >= 0.3 or x <= 0.05 (acceptable()). Calls
// 0.9, 0.5, 0.2, 0.4, 0.1, 0.35, 0.02, 0.6: the best-so-far improves at
// 0.9, 0.5, 0.2, 0.1, 0.02, of which 0.2 and 0.1 fail; the history is 0.9 at
// 1, 0.5 at 2, 0.02 at 7 (hand-computed), never 0.2 or 0.1. A log with a
// limit of 4 grants a batch of 10 four calls (counted, logged) and refuses
// the rest with BudgetExhausted; its best point is 0.4 (the best verified
// call, though no improvement of the best-so-far); a solver that ignores
// its budget is stopped there and answers the best verified point it
// evaluated within it.
class VerifiedAbove : public Problem {
 public:
  std::string name() const override { return "verified-above"; }
  int dimension() const override { return 1; }
  const std::vector<double>& lower() const override { return lo_; }
  const std::vector<double>& upper() const override { return hi_; }
  int num_constraints() const override { return 0; }
  bool acceptable(const double* x) const override { return x[0] >= 0.3 || x[0] <= 0.05; }

 protected:
  double evaluate_fitness(const double* x) const override { return x[0]; }
  void evaluate_smooth(const double* x, double* o, double* g, double*, double*) const override {
    *o = x[0];
    if (g) g[0] = 1;
  }

 private:
  std::vector<double> lo_{0.0}, hi_{1.0};
};

const std::vector<double> kCalls{0.9, 0.5, 0.2, 0.4, 0.1, 0.35, 0.02, 0.6};

class IgnoresItsBudget : public Optimizer {
 public:
  std::string name() const override { return "ignores-its-budget"; }
  long default_budget(const Problem&) const override { return 100; }

 protected:
  Outcome run(const Problem& p, const RunContext&) const override {
    for (int k = 0;; ++k) p.fitness(&kCalls[k % kCalls.size()]);
  }
};

TEST(Success, OnlyVerifiedPointsImproveTheHistory) {
  const VerifiedAbove p;
  EvaluationLog log;
  {
    LogScope scope(p, log);
    for (double x : kCalls) p.fitness(&x);
  }
  log.finalize();
  const std::vector<std::pair<long, double>> expected{{1, 0.9}, {2, 0.5}, {7, 0.02}};
  ASSERT_EQ(log.history().size(), expected.size());
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(log.history()[k].evaluations, expected[k].first);
    EXPECT_EQ(log.history()[k].best, expected[k].second);
    EXPECT_TRUE(log.history()[k].feasible);
  }
  EXPECT_EQ(log.best_point(), std::vector<double>{0.02});

  // The limit: a batch that does not fit is cut at it, then refused.
  const VerifiedAbove q;
  EvaluationLog limited;
  limited.limit(4);
  {
    LogScope scope(q, limited);
    std::vector<std::vector<double>> batch;
    for (int k = 0; k < 10; ++k) batch.push_back({kCalls[k % kCalls.size()]});
    EXPECT_THROW(q.fitness_batch(batch, 1), BudgetExhausted);
    EXPECT_THROW(q.fitness(&kCalls[0]), BudgetExhausted);
  }
  limited.finalize();
  EXPECT_EQ(q.counts().fitness, 4);
  EXPECT_EQ(limited.size(), 4);
  EXPECT_EQ(limited.best_point(), std::vector<double>{0.4});

  // A solver stopped at its budget of 12: 12 calls, the answer 0.02.
  const VerifiedAbove r;
  RunOptions o;
  o.budget = 12;
  const Result res = IgnoresItsBudget().minimize(r, o);
  EXPECT_EQ(r.counts().fitness, 12);
  EXPECT_EQ(res.calls.total(), 12);
  EXPECT_EQ(res.x, std::vector<double>{0.02});
  EXPECT_EQ(res.status, Status::budget_exhausted);
  ASSERT_FALSE(res.history.empty());
  EXPECT_EQ(res.history.back().best, 0.02);
  EXPECT_EQ(res.history.back().evaluations, 7);
}

// A verified answer that is no improvement of the best-so-far (0.4, called
// after 0.2, which fails verification) is the history's last point, at the
// run's last call: the history and the answer agree.
class AnswersAfterAFailingLowerPoint : public Optimizer {
 public:
  std::string name() const override { return "answers-after"; }
  long default_budget(const Problem&) const override { return 10; }

 protected:
  Outcome run(const Problem& p, const RunContext&) const override {
    for (double x : {0.9, 0.2, 0.4}) p.fitness(&x);
    Outcome o;
    o.x = {0.4};
    o.status = Status::converged;
    return o;
  }
};

TEST(Success, AVerifiedAnswerEndsTheHistory) {
  const VerifiedAbove p;
  const Result r = AnswersAfterAFailingLowerPoint().minimize(p, {});
  ASSERT_EQ(r.history.size(), 2u);
  EXPECT_EQ(r.history[0].evaluations, 1);
  EXPECT_EQ(r.history[0].best, 0.9);
  EXPECT_EQ(r.history[1].evaluations, 3);
  EXPECT_EQ(r.history[1].best, 0.4);
}

// Words that match the numbers: a method that fails with a verified answer
// in hand (0.4 passes VerifiedAbove's check) is `stalled`, not `failed`;
// with an answer that fails verification (0.2) it stays `failed`.
class FailsWith : public Optimizer {
 public:
  explicit FailsWith(double x) : x_(x) {}
  std::string name() const override { return "fails-with"; }
  long default_budget(const Problem&) const override { return 10; }

 protected:
  Outcome run(const Problem& p, const RunContext&) const override {
    p.fitness(&x_);
    Outcome o;
    o.x = {x_};
    o.status = Status::failed;
    o.message = "the method's own error";
    return o;
  }

 private:
  double x_;
};

TEST(Status, AFailedMethodWithAVerifiedAnswerIsStalled) {
  const VerifiedAbove p;
  EXPECT_EQ(FailsWith(0.4).minimize(p, {}).status, Status::stalled);
  const VerifiedAbove q;
  EXPECT_EQ(FailsWith(0.2).minimize(q, {}).status, Status::failed);
}

// The budget is a hard limit: the call after the last one it allows is
// refused (the solver stopped, its answer the best point it evaluated within
// the budget). At budgets that cut solvers mid line search, mid generation
// and mid exchange round, on the obstacle case (constraints, exchange
// rounds): the problem's own counters, an oracle apart from the log, never
// pass the budget, and the answer is a point within the bounds whose f is
// its paper fitness. A budget a solver refuses as too small (an InputError
// naming it) is skipped; each solver runs at two budgets at least.
void expect_budget_kept(const std::string& spec) {
  int ran = 0;
  for (long budget : {37L, 333L, 1234L}) {
    const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
    Result r;
    try {
      r = solve(spec, p, budget, 5);
    } catch (const InputError&) {
      continue;
    }
    ++ran;
    const EvalCounts c = p.counts();
    EXPECT_LE(c.fitness + c.objective, budget) << spec << " at " << budget << ": " << r.message;
    EXPECT_EQ(r.calls.total(), c.fitness + c.objective) << spec;
    ASSERT_EQ(static_cast<int>(r.x.size()), p.dimension()) << spec;
    EXPECT_EQ(r.f, p.criteria(r.x.data()).fitness) << spec;
  }
  EXPECT_GE(ran, 2) << spec;
}

TEST_P(SolverContract, BudgetIsAHardLimit) { expect_budget_kept(GetParam()); }

INSTANTIATE_TEST_SUITE_P(AllSolvers, SolverContract, testing::ValuesIn(solver_names()), test_name);

TEST(Chain, BudgetIsAHardLimit) {
  for (const char* spec : {"ga>ipopt", "ga>nlopt:LD_SLSQP", "ga>ceres:lbfgs", "pagmo:sade>ipopt",
                           "random>nlopt:LN_COBYLA", "ga>ipopt>nlopt:LD_SLSQP"})
    expect_budget_kept(spec);
}

TEST(Registry, EveryIssueSolverIsListed) {
  const auto names = solver_names();
  for (const char* n :
       {"ga", "ipopt", "nlopt:GN_DIRECT_L", "nlopt:GN_CRS2_LM", "nlopt:GN_ISRES", "nlopt:GN_ESCH",
        "nlopt:GN_MLSL_LDS", "nlopt:LN_COBYLA", "nlopt:LN_BOBYQA", "nlopt:LN_NELDERMEAD",
        "nlopt:LN_SBPLX", "nlopt:LD_SLSQP", "nlopt:LD_MMA", "nlopt:LD_CCSAQ", "nlopt:LD_LBFGS",
        "nlopt:AUGLAG", "ceres:lbfgs", "ceres:bfgs", "ceres:ncg", "pagmo:sga", "pagmo:de",
        "pagmo:sade", "pagmo:cmaes", "pagmo:pso", "pagmo:xnes", "pagmo:gaco"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST(Registry, UnknownSolverListsValidOnes) {
  try {
    default_registry().create("simplex");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown solver 'simplex'"), std::string::npos);
    EXPECT_NE(m.find("ga"), std::string::npos);
    EXPECT_NE(m.find("nlopt:LN_COBYLA"), std::string::npos);
  }
  EXPECT_THROW(default_registry().create("nlopt:NOT_AN_ALGORITHM"), InputError);
  EXPECT_THROW(parse_chain("ga>>ipopt", default_registry()), InputError);
}

// A verified point beats an unverified one whatever their fitness; among
// equals the lower fitness wins.
TEST(PickBest, VerifiedFirstThenFitness) {
  struct Half : DiskRosenbrock {
    bool acceptable(const double* x) const override { return x[0] > 0; }
  } p;
  const std::vector<double> a{-1, 0}, b{1, 0}, c{2, 0}, none;
  EXPECT_EQ(pick_best(p, {{&a, 1.0}, {&b, 5.0}}), 1u);
  EXPECT_EQ(pick_best(p, {{&b, 5.0}, {&c, 4.0}}), 1u);
  EXPECT_EQ(pick_best(p, {{&a, 3.0}, {&a, 2.0}}), 1u);
  EXPECT_EQ(pick_best(p, {{&none, 0.0}, {&a, 2.0}}), 1u);
  EXPECT_EQ(pick_best(p, {{&b, INFINITY}, {&a, 2.0}}), 1u);  // +inf is never verified
}

TEST(Minimize, StartPointChecked) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  const auto ga = default_registry().create("ga");
  RunOptions o;
  o.x0 = std::vector<double>{1, 2, 3};
  try {
    ga->minimize(p, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "start point x0: expected 9 genes, got 3");
  }
  std::vector<double> x(9);
  for (int i = 0; i < 9; ++i) x[i] = 0.5 * (p.lower()[i] + p.upper()[i]);
  x[7] = p.upper()[7] + 1;
  o.x0 = x;
  try {
    ga->minimize(p, o);
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("gene 8 (" + p.gene_name(7) + ")"), std::string::npos) << m;
    EXPECT_NE(m.find("outside its bounds"), std::string::npos) << m;
  }
  EXPECT_EQ(p.counts().fitness, 0);  // nothing ran
}

TEST(Params, CheckedBeforeAnyRunAndScopedToTheirStage) {
  const Registry& reg = default_registry();
  auto msg = [&](const std::string& spec, std::map<std::string, std::string> params) {
    try {
      make_solver(reg, spec, params);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(msg("ga", {{"populaton", "100"}}),
            "solver 'ga': parameter populaton=100: unknown parameter (valid: population, "
            "generations, offspring, tournament, pc, pm, kernel)");
  EXPECT_EQ(msg("ga", {{"population", "1"}}),
            "solver 'ga': parameter population=1: expected a whole number in [2, 1000000]");
  EXPECT_EQ(msg("ga", {{"pm", "0.1x"}}),
            "solver 'ga': parameter pm=0.1x: expected a number in [0, 1]");
  EXPECT_EQ(msg("ceres:lbfgs", {{"mu_max", "1.7976931348623157e308"}}),
            "solver 'ceres:lbfgs': parameter mu_max=1.7976931348623157e308: expected a number "
            "in [10, 1e+12]");
  EXPECT_EQ(msg("ipopt", {{"mu_strategy", "fast"}}),
            "solver 'ipopt': parameter mu_strategy=fast: expected one of: monotone, adaptive");
  EXPECT_EQ(msg("ipopt", {{"option.no_such_option", "1"}}),
            "solver 'ipopt': parameter option.no_such_option=1: Ipopt rejects the value ('Tried to "
            "set Option: no_such_option. It is not a valid option. Please check the list of "
            "available options.')");
  EXPECT_EQ(msg("ga>pagmo:de", {{"population", "100"}}),
            "--param population=100: ambiguous in 'ga>pagmo:de': declared by ga and pagmo:de; "
            "write ga.population=100 or pagmo:de.population=100");
  EXPECT_NE(msg("ga>ipopt", {{"nonsense", "1"}}).find("no stage of 'ga>ipopt' has this parameter"),
            std::string::npos);
  EXPECT_EQ(msg("ga>ipopt", {{"ga.population", "50"}, {"tol", "1e-9"}}), "no error");
  EXPECT_EQ(msg("hybrid", {{"collapse_min_runs", "3"}}),
            "solver 'hybrid': collapse_min_runs 3 exceeds collapse_runs 2 (the runs at least "
            "against the runs at most: set collapse_min_runs <= collapse_runs)");
  EXPECT_EQ(msg("hybrid", {{"collapse_runs", "1"}}),
            "solver 'hybrid': collapse_min_runs 2 exceeds collapse_runs 1 (the runs at least "
            "against the runs at most: set collapse_min_runs <= collapse_runs)");
  EXPECT_EQ(msg("hybrid", {{"collapse_min_runs", "3"}, {"collapse_runs", "3"}}), "no error");
  // Scoped values reach their stage only.
  const auto chain = make_solver(reg, "ga>pagmo:de", {{"ga.population", "30"}, {"pagmo:de.population", "12"}});
  const DiskRosenbrock p;
  RunOptions o;
  o.budget = 1000;
  const Result r = chain->minimize(p, o);
  ASSERT_EQ(r.stages.size(), 2u);
  auto value = [](const Result& s, const std::string& key) {
    for (const auto& [k, v] : s.params)
      if (k == key) return v;
    return std::string("absent");
  };
  EXPECT_EQ(value(r.stages[0], "population"), "30");
  EXPECT_EQ(value(r.stages[1], "population"), "12");
  EXPECT_EQ(value(r.stages[1], "pc"), "absent");
}

// The niche archive keeps distinct good points: a point within the radius
// (bound-normalised infinity norm) of a better one is dropped, a better one
// replaces its near neighbours, the worst goes past the capacity, +inf never
// enters.
TEST(Archive, DistinctNichesBestFirst) {
  struct Box : DiskRosenbrock {
    const std::vector<double>& lower() const override { return lo; }
    const std::vector<double>& upper() const override { return hi; }
    std::vector<double> lo{0, 0}, hi{10, 10};
  } p;
  Archive a(p, 2, 0.1);  // radius 0.1 of a span of 10: 1.0 in each gene
  a.insert({1, 1}, 5);
  a.insert({1.5, 1.5}, 4);   // near (1, 1) and better: replaces it
  a.insert({1.2, 1.2}, 6);   // near (1.5, 1.5), worse: dropped
  a.insert({5, 5}, 3);       // a niche of its own
  a.insert({9, 9}, INFINITY);  // infeasible: never kept
  EXPECT_EQ(a.best_first(), (std::vector<std::vector<double>>{{5, 5}, {1.5, 1.5}}));
  a.insert({8, 8}, 1);  // a third niche: the worst (f = 4) goes
  EXPECT_EQ(a.best_first(), (std::vector<std::vector<double>>{{8, 8}, {5, 5}}));
}
