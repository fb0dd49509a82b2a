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

using namespace armplan;

// The hybrid's record of a run (Result::report).
static const HybridRecord& record_of(const Result& r) {
  const auto* rec = dynamic_cast<const HybridRecord*>(r.report.get());
  if (!rec) throw std::logic_error("not a hybrid run's result: " + r.solver);
  return *rec;
}


namespace {

// min (1 - x)^2 + 100 (y - x^2)^2  s.t.  x^2 + y^2 <= 2,  (x, y) in [-1.5, 1.5]^2.
// Optimum (1, 1), f = 0, the constraint active there. The fitness form is +inf
// outside the disk (beyond 1e-9), as the paper fitness is on collision.
class DiskRosenbrock : public Problem {
 public:
  explicit DiskRosenbrock(bool throw_inside = false) : throw_(throw_inside) {}
  // Every computation of the fitness, counted or not (the problem's
  // counters see only the counted ones).
  mutable std::atomic<long> computed{0};
  std::string name() const override { return "disk-rosenbrock"; }
  int dimension() const override { return 2; }
  const std::vector<double>& lower() const override { return lo_; }
  const std::vector<double>& upper() const override { return hi_; }
  int num_constraints() const override { return 1; }

 protected:
  double evaluate_fitness(const double* x) const override {
    if (throw_) throw std::runtime_error("boom from inside the fitness");
    ++computed;
    // Feasible within 1e-9, the tolerance the checks below use: penalty
    // methods end a hair outside the disk.
    return x[0] * x[0] + x[1] * x[1] <= 2 + 1e-9 ? f(x) : INFINITY;
  }
  void evaluate_smooth(const double* x, double* obj, double* g, double* c, double* J) const override {
    if (throw_) throw std::runtime_error("boom from inside the smooth form");
    *obj = f(x);
    if (g) {
      g[0] = -2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]);
      g[1] = 200 * (x[1] - x[0] * x[0]);
    }
    if (c) c[0] = x[0] * x[0] + x[1] * x[1] - 2;
    if (J) {
      J[0] = 2 * x[0];
      J[1] = 2 * x[1];
    }
  }

 private:
  static double f(const double* x) {
    return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
  }
  bool throw_;
  std::vector<double> lo_{-1.5, -1.5}, hi_{1.5, 1.5};
};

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

Result solve(const std::string& solver, const Problem& p, long budget, std::uint64_t seed = 1,
             std::optional<std::vector<double>> x0 = std::nullopt) {
  RunOptions o;
  o.budget = budget;
  o.seed = seed;
  o.threads = 1;
  o.x0 = x0;
  return run_spec(default_registry(), solver, p, o);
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

// The hybrid (src/optimizers/hybrid.hpp) reaches the best known basin of
// paper-free on a seed where ga>ipopt stops in the second one (+1.75%): the
// oracle is the issue's independent reference, 11.813 (a long
// differential-evolution run of an independent model of the problem),
// within 0.1%; verified; within its budget; the same point from the same
// seed. And on paper-obstacle, with no clearance margin, the exchange
// method's verified optimum: within 0.1% of the paper fitness of the best
// basin on the 99 samples (17.068, which grazes the obstacle between them).
// On both, the torque limits hold between the samples to the exchange
// method's precision (its exact rounds), not only within the dense check's
// tolerance (1e-3).
TEST(Hybrid, ReachesTheBestKnownBasins) {
  const std::map<std::string, double> best = {{"paper-free", 11.813}, {"paper-obstacle", 17.068}};
  for (const auto& [scenario, reference] : best) {
    const TrajectoryProblem p(*builtin_scenario(scenario));
    // paper-free: seed 3, where ga>ipopt stops in the second basin (12.02);
    // paper-obstacle: seed 2.
    for (std::uint64_t seed : {scenario == "paper-free" ? 3 : 2}) {
      RunOptions o;
      o.seed = seed;
      const Result r = run_spec(default_registry(), "hybrid", p, o);
      const Verification v = p.verify(r.x.data());
      EXPECT_TRUE(v.feasible) << scenario << " seed " << seed << ": " << r.message;
      EXPECT_LE(v.peak_torque_ratio, 1 + kExchangeTorqueSlack) << scenario << ": " << r.message;
      EXPECT_LE(r.f, reference * 1.001) << scenario << " seed " << seed << ": " << r.message;
      EXPECT_GE(r.f, reference * 0.999) << "better than the best known: check the oracle";
      EXPECT_LE(r.calls.total(), 19000 + 50);
      std::printf("%s seed %d: hybrid %.4f (peak %.5f, clearance %.5f), %ld calls: %s\n",
                  scenario.c_str(), int(seed), r.f, v.peak_torque_ratio, v.min_clearance,
                  r.calls.total(), r.message.c_str());
      if (scenario == "paper-free") {
        const Result again = run_spec(default_registry(), "hybrid", p, o);
        EXPECT_EQ(again.x, r.x);
      }
    }
  }
}

// The hybrid's CMA-ES stage (IPOP-CMA-ES): after the GA's share, pagmo's
// CMA-ES from its own random population, restarted with a doubled population
// while ten generations of it fit in what is left of its share; the best
// champion is the first point SLSQP refines. Oracles: the shares of the
// budget; each CMA-ES run reproduced by pagmo:cmaes
// alone with the population, budget and seed the rule gives it; the first
// refinement reproduced by SLSQP alone from that champion.
TEST(Hybrid, CmaesRestartsWithADoubledPopulationAndItsChampionIsRefinedFirst) {
  // payload/x3/3, seed 5, where the first CMA-ES run stops (its ftol)
  // before the half of the budget given to it here and the restart's
  // champion is the better one (so the order of the starts is tested).
  const TrajectoryProblem p(suite_instance("payload/x3/3"));
  const long budget = 19000, ga_budget = 3800, cmaes_budget = 9500;
  RunOptions o;
  o.seed = 5;
  o.budget = budget;
  std::unique_ptr<Optimizer> hybrid = default_registry().create("hybrid");
  hybrid->configure({{"global_share", "0.2"}, {"cmaes_share", "0.5"}, {"collapse_share", "0"}});
  const Result r = hybrid->minimize(p, o);
  ASSERT_GE(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[0].solver, "ga");
  EXPECT_EQ(r.stages[0].calls.total(), ga_budget);

  long spent = 0, population = 20;
  size_t stage = 1, champion_stage = 0;
  std::vector<double> champion;
  double champion_f = INFINITY;
  while (cmaes_budget - spent >= 10 * population) {
    ASSERT_LT(stage, r.stages.size());
    const Result& c = r.stages[stage];
    EXPECT_EQ(c.solver, "pagmo:cmaes");
    std::unique_ptr<Optimizer> alone = default_registry().create("pagmo:cmaes");
    alone->configure({{"population", std::to_string(population)}});
    RunOptions co;
    co.budget = cmaes_budget - spent;
    co.seed = derive_seed(o.seed, SeedStream::cmaes, stage);
    const Result a = alone->minimize(p, co);
    EXPECT_EQ(c.x, a.x) << "run " << stage;
    EXPECT_EQ(c.calls.total(), a.calls.total()) << "run " << stage;
    if (a.f < champion_f) {
      champion_f = a.f;
      champion = a.x;
      champion_stage = stage;
    }
    spent += a.calls.total();
    population *= 2;
    ++stage;
  }
  EXPECT_GE(stage, 3u) << "at least one restart (CMA-ES stops early on this problem)";
  EXPECT_GT(champion_stage, 1u) << "the best champion is a restart's (not the first in order)";
  EXPECT_LE(spent, cmaes_budget);
  ASSERT_LT(stage, r.stages.size());
  EXPECT_NE(r.stages[stage].solver, "pagmo:cmaes") << "no run beyond the rule";
  const StageRecord* cmaes = record_of(r).stage(HybridStage::cmaes);
  ASSERT_NE(cmaes, nullptr);
  EXPECT_EQ(cmaes->runs, static_cast<long>(stage - 1));
  EXPECT_EQ(cmaes->calls, spent);
  EXPECT_EQ(cmaes->best, champion_f);

  RunOptions so;
  so.x0 = champion;
  so.exact_limits = false;  // the hybrid's screening runs (its polish has them)
  so.budget = 400;  // local_budget: less than the budget left after the reserve
  so.seed = derive_seed(o.seed, SeedStream::local, 1);
  const Result first = default_registry().create("nlopt:LD_SLSQP")->minimize(p, so);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_EQ(r.candidates[0], first.x);
  EXPECT_LE(r.calls.total(), budget + 50);
}

// The basin hops' schedule against a hand-written sequence: near steps,
// one far step after `far_after` rejections in a row, the count reset by an
// accepted hop or by the far hop; far 0: always near.
TEST(Hybrid, HopScheduleTakesOneFarHopAfterEnoughRejections) {
  HopSchedule s(0.1, 0.5, 3);
  // accepted?  r r a r r r [far] r r r [far] a ...
  const std::vector<bool> accepted = {false, false, true,  false, false, false,
                                      false, false, false, false, false, true};
  const std::vector<double> expected = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
                                        0.5, 0.1, 0.1, 0.1, 0.5, 0.1};
  for (size_t i = 0; i < accepted.size(); ++i) {
    EXPECT_EQ(s.step(), expected[i]) << "hop " << i;
    EXPECT_EQ(s.far_next(), expected[i] == 0.5) << "hop " << i;
    s.record(accepted[i]);
  }
  HopSchedule accepted_far(0.1, 0.5, 1);
  accepted_far.record(false);
  EXPECT_EQ(accepted_far.step(), 0.5);
  accepted_far.record(true);  // the far hop accepted
  EXPECT_EQ(accepted_far.step(), 0.1);
  HopSchedule never(0.1, 0, 1);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(never.step(), 0.1);
    never.record(false);
  }
}

// The default basin hop (reset_hop): exactly `genes` genes redrawn, each
// gene as often as any other (genes/n of the hops, a binomial count within
// 4 sigma), every pair of genes as often as any other (without
// replacement: genes (genes - 1) / (n (n - 1))), the redrawn values uniform
// on their own ranges (the mean, the variance (hi - lo)^2 / 12 and the
// quartiles of the uniform law, each within 4 standard errors), the other
// genes kept bit for bit.
TEST(Hybrid, ResetHopRedrawsAFewGenesUniformly) {
  const std::vector<double> lower = {-3, -3, -3, -1, -0.8, -0.8, -0.8, 0.1, 0.1},
                            upper = {3, 3, 3, 1, 0.8, 0.8, 0.8, 8, 8};
  std::vector<double> x(9);
  for (int i = 0; i < 9; ++i) x[i] = lower[i] + (upper[i] - lower[i]) * (i + 1) / 11.0;
  const int n = 9, genes = 3, draws = 40000;
  Rng rng(12345);
  std::vector<int> chosen(n, 0);
  std::vector<std::vector<int>> pairs(n, std::vector<int>(n, 0));
  std::vector<double> sum(n, 0), sum2(n, 0);
  std::vector<int> below_quarter(n, 0), below_half(n, 0);
  for (int d = 0; d < draws; ++d) {
    const std::vector<double> y = reset_hop(x, lower, upper, genes, rng);
    ASSERT_EQ(y.size(), x.size());
    std::vector<int> changed;
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(y[i], lower[i]);
      ASSERT_LT(y[i], upper[i]);
      if (y[i] != x[i]) {
        changed.push_back(i);
        const double u = (y[i] - lower[i]) / (upper[i] - lower[i]);
        sum[i] += u;
        sum2[i] += u * u;
        below_quarter[i] += u < 0.25;
        below_half[i] += u < 0.5;
      }
    }
    ASSERT_EQ(changed.size(), size_t(genes)) << "draw " << d;
    for (int i : changed) {
      ++chosen[i];
      for (int j : changed)
        if (j > i) ++pairs[i][j];
    }
  }
  const auto within = [](double count, double trials, double p) {
    return std::abs(count - trials * p) <= 4 * std::sqrt(trials * p * (1 - p));
  };
  const double p_pair = double(genes * (genes - 1)) / (n * (n - 1));
  for (int i = 0; i < n; ++i) {
    EXPECT_TRUE(within(chosen[i], draws, double(genes) / n)) << "gene " << i << ": " << chosen[i];
    for (int j = i + 1; j < n; ++j)
      EXPECT_TRUE(within(pairs[i][j], draws, p_pair)) << i << "," << j << ": " << pairs[i][j];
    const double m = chosen[i], mean = sum[i] / m, var = sum2[i] / m - mean * mean;
    EXPECT_NEAR(mean, 0.5, 4 * std::sqrt(1.0 / 12 / m)) << "gene " << i;
    EXPECT_NEAR(var, 1.0 / 12, 4 * std::sqrt((1.0 / 80 - 1.0 / 144) / m)) << "gene " << i;
    EXPECT_TRUE(within(below_quarter[i], m, 0.25)) << "gene " << i;
    EXPECT_TRUE(within(below_half[i], m, 0.5)) << "gene " << i;
  }
  // More genes than the vector has: all redrawn; none: the point itself.
  const std::vector<double> all = reset_hop(x, lower, upper, 50, rng);
  for (int i = 0; i < n; ++i) EXPECT_NE(all[i], x[i]) << "gene " << i;
  EXPECT_EQ(reset_hop(x, lower, upper, 0, rng), x);
}

namespace {
// The suite's reference of an instance, and its fitness
// (suites/armplan-v1-references.json: the best verified run of all suite
// benches, an independent record).
bench::Reference suite_reference_entry(const std::string& instance) {
  return bench::load_references(std::string(ARMPLAN_SOURCE_DIR) +
                                "/suites/armplan-v1-references.json")
      .at(instance);
}
double suite_reference(const std::string& instance) {
  return suite_reference_entry(instance).fitness;
}
}  // namespace

// The reset hops in the hybrid: on payload/x3/3, seed 1, every niche and
// CMA-ES run ends in the basin at 23.35 (+33% over the suite's reference,
// 17.59, an independent record: the best verified run of all suite
// benches); the near hops (reset_genes=0) stay there, the default's hops
// that redraw 3 genes reach the reference's basin. Both verified.
TEST(Hybrid, ResetHopsReachTheBasinTheNearHopsMiss) {
  const double reference = suite_reference("payload/x3/3");
  const TrajectoryProblem p(suite_instance("payload/x3/3"));
  RunOptions o;
  o.seed = 1;
  o.threads = 1;
  std::unique_ptr<Optimizer> reset = default_registry().create("hybrid"),
                             near = default_registry().create("hybrid");
  // Without the collapsed first segment's search, which reaches that basin
  // by another way (this test tells the hops apart).
  reset->configure({{"collapse_share", "0"}});
  near->configure({{"reset_genes", "0"}, {"collapse_share", "0"}});
  const Result r = reset->minimize(p, o), n = near->minimize(p, o);
  EXPECT_TRUE(p.verify(r.x.data()).feasible) << r.message;
  EXPECT_TRUE(p.verify(n.x.data()).feasible) << n.message;
  EXPECT_EQ(record_of(r).reset_genes, 3);
  EXPECT_EQ(record_of(n).reset_genes, 0);
  ASSERT_NE(record_of(r).stage(HybridStage::hops), nullptr);
  EXPECT_GT(record_of(r).stage(HybridStage::hops)->runs, 0);
  EXPECT_LE(r.f, reference * 1.01) << r.message;
  EXPECT_GE(r.f, reference * 0.999) << "better than the reference: check the oracle";
  EXPECT_GT(n.f, reference * 1.2) << "the near hops now reach it too: the test no longer "
                                     "tells the hops apart; "
                                  << n.message;
}

// The same seed gives the same run, call for call, when the run is long
// enough for the order of the linear algebra's rounding to show: the
// hybrid's Ipopt polish on arms/n3/5 seed 2 runs to its budget (about 270
// iterations on the shared exchange rows). With ATLAS's LAPACK and BLAS (the
// system's alternatives here) the polish took 264 iterations in some runs
// and 277 in others, in one process as in separate ones; with the reference
// ones (ARMPLAN_REFERENCE_BLAS_LAPACK, top-level CMakeLists.txt) every run is the
// same; built with it OFF this test failed in 2 of 2 runs (docs/architecture.md,
// "Reproducibility"). The oracle is the first run.
TEST(Hybrid, SameSeedSameCallsWhenIpoptRunsLong) {
  const TrajectoryProblem p(suite_instance("arms/n3/5"));
  RunOptions o;
  o.seed = 2;
  o.threads = 1;
  const Result first = run_spec(default_registry(), "hybrid", p, o);
  ASSERT_GE(first.stages.size(), 3u);
  const Result& polish = first.stages[first.stages.size() - 2];
  ASSERT_EQ(polish.solver, "ipopt") << first.message;
  ASSERT_EQ(polish.status, Status::budget_exhausted) << "the polish converges now: the test no "
                                                        "longer runs it long; "
                                                     << polish.message;
  for (int again = 0; again < 3; ++again) {
    const Result r = run_spec(default_registry(), "hybrid", p, o);
    EXPECT_EQ(r.x, first.x) << "run " << again + 2;
    EXPECT_EQ(r.calls.smooth_value, first.calls.smooth_value) << "run " << again + 2;
    EXPECT_EQ(r.calls.smooth_derivatives, first.calls.smooth_derivatives) << "run " << again + 2;
    EXPECT_EQ(r.stages[r.stages.size() - 2].message, polish.message) << "run " << again + 2;
  }
}

namespace {

// The largest |tau_i| / tau_i,max of x on p's dense grid, by a scan of its
// dense samples written here (the retiming tests' oracle).
double dense_peak(const TrajectoryProblem& p, const std::vector<double>& x) {
  double r = 0;
  for (const Sample& smp : p.dense_samples(x.data()))
    for (int i = 0; i < p.scenario().robot.dof(); ++i)
      r = std::max(r, std::abs(smp.tau[i]) / p.scenario().robot.torque_limits[i]);
  return r;
}
RunOptions one_thread_run(long budget) {
  RunOptions o;
  o.seed = 1;
  o.threads = 1;
  o.budget = budget;
  return o;
}
// The hybrid with `params`, and without the collapsed first segment's
// search unless they set it: the retiming tests' premises are seeds of the
// hybrid before that stage, and the steps they test come after it.
Result hybrid_with(const TrajectoryProblem& p, const RunOptions& o,
                   std::map<std::string, std::string> params) {
  params.emplace("collapse_share", "0");
  const std::unique_ptr<Optimizer> h = default_registry().create("hybrid");
  h->configure(params);
  return h->minimize(p, o);
}

// With one run of stage 0 (`params` make it so): that run is `first`, bit for
// bit, and the GA has its whole 30% of the budget.
void expect_stage0_once(const TrajectoryProblem& p, const RunOptions& o, const Result& first,
                        std::map<std::string, std::string> params) {
  params.emplace("collapse_share", "0.08");
  const Result once = hybrid_with(p, o, params);
  ASSERT_GE(once.stages.size(), 2u);
  EXPECT_EQ(once.stages[0].x, first.x);
  EXPECT_EQ(once.stages[1].solver, "ga");
  EXPECT_EQ(once.stages[1].calls.total(), static_cast<long>(0.3 * o.budget));
}

}  // namespace

// The hybrid's last step (max_retime): where its exact rounds leave the
// answer over a torque limit by less than the dense check's tolerance, the
// answer is that point's path slowed by within_limits' factor, bit for bit,
// and keeps every limit on the dense grid (scanned here); its fitness rises
// by exactly (alpha - 1) t_T. arms/n3/1, seed 1, budget 6,000: its answer
// without the step (and without steps 7 and 8, which would replace it) is
// over by about 1e-4 (the premise, checked).
TEST(Hybrid, AnswerOverATorqueLimitIsSlowedUntilItKeepsIt) {
  const TrajectoryProblem p(suite_instance("arms/n3/1"));
  const RunOptions o = one_thread_run(6000);
  auto peak = [&](const std::vector<double>& x) { return dense_peak(p, x); };
  const Result before =
      hybrid_with(p, o, {{"max_retime", "1"}, {"tighten", "0"}, {"fallback_within", "0"}});
  ASSERT_GT(peak(before.x), 1.0 + 1e-6) << "the premise: over a limit; " << before.message;
  ASSERT_TRUE(p.verify(before.x.data()).feasible);
  const Result r = hybrid_with(p, o, {});
  const Problem::Retimed slower = p.within_limits(before.x.data(), 1.01);
  ASSERT_FALSE(slower.x.empty());
  EXPECT_EQ(r.x, slower.x) << r.message;
  EXPECT_LE(peak(r.x), 1.0);
  EXPECT_TRUE(p.verify(r.x.data()).feasible);
  EXPECT_EQ(record_of(r).retime_alpha, slower.alpha);
  EXPECT_EQ(record_of(before).retime_alpha, 1.0);
  EXPECT_EQ(r.calls.total(), before.calls.total());  // the step calls nothing
  const Criteria a = p.criteria(before.x.data()), b = p.criteria(r.x.data());
  EXPECT_NEAR(b.fitness - a.fitness, (slower.alpha - 1) * a.t_T, 1e-9);
}

// Step 7: an answer over a torque limit that no slowing brings under it
// (payload/x2/1, seed 1, budget 4,000: with the step off, and step 8 off,
// which would replace it, the answer is over
// by about 1e-5 and within_limits finds no factor, the premise, checked;
// gravity holds its peak) is solved once more by SLSQP's exact rounds on the
// tightened view (Problem::tightened). The answer keeps every limit on the
// dense grid (scanned here), is verified, is that last stage's, whose calls
// are all the calls it adds, and its fitness is within 1e-4 relative of the
// answer before (the limits move by 3e-5).
TEST(Hybrid, AnswerThatNoSlowingKeepsIsSolvedWithTighterLimits) {
  const TrajectoryProblem p(suite_instance("payload/x2/1"));
  const RunOptions o = one_thread_run(4000);
  auto peak = [&](const std::vector<double>& x) { return dense_peak(p, x); };
  const Result before = hybrid_with(p, o, {{"tighten", "0"}, {"fallback_within", "0"}});
  ASSERT_GT(peak(before.x), 1.0 + 1e-6) << "the premise: over a limit; " << before.message;
  ASSERT_TRUE(p.verify(before.x.data()).feasible);
  ASSERT_TRUE(p.within_limits(before.x.data(), 1.01).x.empty()) << "the premise: no slowing keeps it";
  const Result r = hybrid_with(p, o, {});
  EXPECT_LE(peak(r.x), 1.0) << r.message;
  EXPECT_TRUE(p.verify(r.x.data()).feasible);
  const StageRecord* tighten = record_of(r).stage(HybridStage::tighten);
  ASSERT_NE(tighten, nullptr);
  EXPECT_EQ(tighten->stopped, StageStop::done);
  EXPECT_EQ(tighten->calls, r.stages.back().calls.total());
  EXPECT_EQ(record_of(before).stage(HybridStage::tighten), nullptr);
  ASSERT_EQ(r.stages.size(), before.stages.size() + 1);
  EXPECT_EQ(r.x, r.stages.back().x);
  EXPECT_EQ(r.calls.total() - before.calls.total(), r.stages.back().calls.total());
  EXPECT_LE(r.calls.total(), o.budget);
  const double fa = p.criteria(before.x.data()).fitness, fb = p.criteria(r.x.data()).fitness;
  EXPECT_NEAR(fb, fa, 1e-4 * fa);
}

// Stage 0, the collapsed first segment (collapse_share, 0.08): pagmo's DE on
// the subspace TrajectoryProblem::collapsed_start gives (the first via
// posture at the start's, t_1 at its 0.1 s bound), its best a member of the
// GA's first population. On obstacles/k1/1, seed 5, the hybrid without it
// ends 2.5% above the suite's reference (the premise, checked; the best
// verified run of all suite benches, an independent record: its best
// known point has t_1 = 0.1 s and the via posture at the start's), with it
// within 1%: the basin that stage opens. The stage's point has the pins,
// its calls are its share, and the GA's best is at least as good (it was
// seeded with that point and keeps its best).
TEST(Hybrid, CollapsedFirstSegmentOpensTheBasinTheOtherStagesMiss) {
  const double reference = suite_reference("obstacles/k1/1");
  const TrajectoryProblem p(suite_instance("obstacles/k1/1"));
  RunOptions o = one_thread_run(19000);
  o.seed = 5;
  const Result without = hybrid_with(p, o, {});
  ASSERT_GT(without.f, reference * 1.02) << "the premise: the other stages miss it; "
                                         << without.message;
  const Result r = run_spec(default_registry(), "hybrid", p, o);
  EXPECT_TRUE(p.verify(r.x.data()).feasible) << r.message;
  EXPECT_LE(r.f, reference * 1.01) << r.message;
  EXPECT_GE(r.f, reference * 0.999) << "better than the reference: check the oracle";
  ASSERT_GE(r.stages.size(), 3u);  // stage 0 twice (collapse_min_runs), the GA
  for (int k = 0; k < 2; ++k) {
    const Result& c = r.stages[k];
    EXPECT_EQ(c.solver, "pagmo:de (collapsed first segment)");
    for (const Problem::Pin& pin : p.collapsed_start()) EXPECT_EQ(c.x[pin.gene], pin.value);
    EXPECT_LE(c.calls.total(), static_cast<long>(0.08 * 19000));
    EXPECT_GE(c.calls.total(), static_cast<long>(0.08 * 19000) - 15);  // its population's last generation
    EXPECT_LE(r.stages[2].f, c.f);
  }
  EXPECT_EQ(r.stages[2].solver, "ga");
  EXPECT_LE(r.calls.total(), o.budget);
}

// Step 2's starts over a torque limit (retime_starts): the start is first
// the same path traversed slower, just enough to keep the limits, and SLSQP
// starts from there. paper/free, seed 1, budget 2,000, the GA given the
// suite's reference point (the best verified run of all suite benches, 1 +
// 2.8e-4 over a limit on the dense grid: the premise, checked) and no other
// global stage: the GA keeps that point (checked), so it is the first start.
// The test's own oracle for the slowed start: the genes scaled by hand (via
// velocities / alpha, segment times x alpha), every limit kept on the dense
// grid (scanned here) and kept by no factor 1e-6 smaller. The first SLSQP
// answer is SLSQP's own from that start (run here with the hybrid's options),
// and from the point itself with the step off; the slowed start is an
// answer, so the run's is no worse.
TEST(Hybrid, StartOverATorqueLimitIsSlowedIntoTheLimitsFirst) {
  const std::string instance = "paper/free";
  const TrajectoryProblem p(suite_instance(instance));
  const std::vector<double> x0 = suite_reference_entry(instance).x;
  ASSERT_GT(dense_peak(p, x0), 1.0 + 1e-4) << "the premise: the start is over a limit";
  ASSERT_TRUE(p.verify(x0.data()).feasible);
  RunOptions o = one_thread_run(2000);
  o.x0 = x0;
  const std::map<std::string, std::string> alone = {{"cmaes_share", "0"}};
  const Result on = hybrid_with(p, o, alone);
  auto off_params = alone;
  off_params.emplace("retime_starts", "0");
  const Result off = hybrid_with(p, o, off_params);
  ASSERT_EQ(on.stages.at(0).solver, "ga");
  ASSERT_EQ(on.stages[0].x, x0) << "the premise: the GA keeps its start";

  const Problem::Retimed w = p.within_limits(x0.data(), 1.01);
  ASSERT_EQ(w.x.size(), x0.size());
  ASSERT_GT(w.alpha, 1.0);
  const Layout L = layout_of(p.scenario());
  for (int i = 0; i < p.dimension(); ++i) {
    const double by_hand = i >= L.times()        ? x0[i] * w.alpha
                           : i >= L.velocities() ? x0[i] / w.alpha
                                                 : x0[i];
    EXPECT_NEAR(w.x[i], by_hand, 1e-12 * std::max(1.0, std::abs(by_hand))) << "gene " << i;
  }
  EXPECT_LE(dense_peak(p, w.x), 1.0);
  EXPECT_TRUE(p.verify(w.x.data()).feasible);
  EXPECT_GT(dense_peak(p, p.time_scaled(x0.data(), w.alpha - 1e-6)), 1.0) << "not the smallest";

  auto slsqp_from = [&](const std::vector<double>& start) {
    RunOptions so;
    so.x0 = start;
    so.exact_limits = false;  // the hybrid's screening runs (its polish has them)
    so.threads = 1;
    so.budget = 400;  // local_budget
    so.seed = derive_seed(o.seed, SeedStream::local, 1);
    return default_registry().create("nlopt:LD_SLSQP")->minimize(p, so);
  };
  ASSERT_FALSE(on.candidates.empty());
  ASSERT_FALSE(off.candidates.empty());
  EXPECT_EQ(on.candidates[0], slsqp_from(w.x).x);
  EXPECT_EQ(off.candidates[0], slsqp_from(x0).x);
  EXPECT_GE(record_of(on).slowed_starts, 1);
  EXPECT_EQ(record_of(off).slowed_starts, 0);
  EXPECT_LE(on.f, p.criteria(w.x.data()).fitness) << on.message;
  EXPECT_LE(on.calls.total(), o.budget + 50);  // the polish's last iteration may overrun
}

// Step 5b (keep_within): with exact limits, an answer of an earlier stage
// that keeps every limit on the dense grid is the run's when the exact
// rounds end above it. paper/free, seed 1, budget 2,000: the GA is given
// the suite's reference point slowed into the limits (within_limits; the
// test checks the limits by its own scan, and that the GA keeps the point);
// with the step off the exact rounds end above it (the premise, checked),
// by default the answer is that point or a better one, verified and within
// the limits (scanned here).
TEST(Hybrid, AnswerWithinTheLimitsOfAnEarlierStageIsKept) {
  const std::string instance = "paper/free";
  const TrajectoryProblem p(suite_instance(instance));
  const std::vector<double> ref = suite_reference_entry(instance).x;
  const std::vector<double> slowed = p.within_limits(ref.data(), 1.01).x;
  ASSERT_EQ(slowed.size(), ref.size());
  ASSERT_LE(dense_peak(p, slowed), 1.0);
  ASSERT_TRUE(p.verify(slowed.data()).feasible);
  const double f0 = p.criteria(slowed.data()).fitness;
  RunOptions o = one_thread_run(6000);
  o.x0 = ref;
  const Result off = hybrid_with(p, o, {{"cmaes_share", "0"}, {"keep_within", "0"}});
  ASSERT_EQ(off.stages.at(0).solver, "ga");
  ASSERT_EQ(off.stages[0].x, ref) << "the premise: the GA keeps its start";
  ASSERT_GT(off.f, f0) << "the premise: the exact rounds end above it; " << off.message;
  const Result on = hybrid_with(p, o, {{"cmaes_share", "0"}});
  EXPECT_LE(on.f, f0) << on.message;
  EXPECT_LE(dense_peak(p, on.x), 1.0);
  EXPECT_TRUE(p.verify(on.x.data()).feasible);
  EXPECT_NEAR(on.f, p.criteria(on.x.data()).fitness, 1e-12 * on.f);
  ASSERT_NE(record_of(on).stage(HybridStage::keep_within), nullptr);
  EXPECT_EQ(record_of(on).kept_f, on.f);
  EXPECT_GT(record_of(on).replaced_f, on.f);
  EXPECT_EQ(record_of(off).stage(HybridStage::keep_within), nullptr);
  EXPECT_LE(on.calls.total(), o.budget);
}

// Stage 0 runs twice by default (collapse_min_runs, 2) even when its first
// run finds a feasible point, the second with another seed and a share of
// its own that the GA pays for. obstacles/k1/1, seed 1, budget 4,000
// (stage 0's share 320 calls): the first run's best is feasible (checked on
// the problem); the second is, bit for bit, pagmo's DE run here by hand on
// the subspace (PinnedGenes at the problem's pins) with the second seed
// (derive_seed's second of its stream) and the share; the GA's calls are its 30% less the
// two runs' calls beyond one share, and its best is at least the better
// run's. With collapse_min_runs=1, one run (the same first run) and the GA
// with its whole share.
TEST(Hybrid, CollapsedSearchRunsTwiceByDefault) {
  const TrajectoryProblem p(suite_instance("obstacles/k1/1"));
  RunOptions o = one_thread_run(4000);
  o.seed = 1;
  const Result r = run_spec(default_registry(), "hybrid", p, o);
  ASSERT_GE(r.stages.size(), 3u);
  const Result &first = r.stages[0], &second = r.stages[1], &ga = r.stages[2];
  ASSERT_EQ(first.solver, "pagmo:de (collapsed first segment)");
  ASSERT_TRUE(std::isfinite(p.criteria(first.x.data()).fitness))
      << "the premise: the first run finds a feasible point; " << r.message;
  ASSERT_EQ(second.solver, "pagmo:de (collapsed first segment)");
  ASSERT_EQ(ga.solver, "ga");
  const long share = static_cast<long>(0.08 * 4000);

  const PinnedGenes sub(p, p.collapsed_start());
  const std::unique_ptr<Optimizer> de = default_registry().create("pagmo:de");
  de->configure({{"population", "15"}, {"variant", "6"}, {"F", "0.8"}, {"CR", "0.7"}});
  RunOptions so;
  so.budget = share;
  so.seed = derive_seed(o.seed, SeedStream::collapse, 2);
  so.threads = 1;
  const Result by_hand = de->minimize(sub, so);
  EXPECT_EQ(second.x, sub.full(by_hand.x));
  EXPECT_EQ(second.f, by_hand.f);
  EXPECT_EQ(second.f, p.criteria(second.x.data()).fitness);
  EXPECT_NE(first.x, second.x);

  EXPECT_EQ(ga.calls.total(), static_cast<long>(0.3 * 4000) -
                                  (first.calls.total() + second.calls.total() - share));
  EXPECT_LE(ga.f, std::min(first.f, second.f));
  EXPECT_LE(r.calls.total(), o.budget + 50);  // the polish's last iteration may overrun

  expect_stage0_once(p, o, first, {{"collapse_min_runs", "1"}});
}

// Stage 0 runs again, with another seed and its own share, when its first
// run finds no feasible point (collapse_runs, 2; here with
// collapse_min_runs=1, so that only that makes it run again), and the GA
// pays for it.
// obstacles/k3/2, seed 2, budget 4,000 (stage 0's share 320 calls): the
// first run's best collides (its paper fitness is infinite: checked here
// on the problem), the second's does not; both have the pins; the GA's
// calls are its 30% less the second run's; the GA's best is at least the
// second run's (its first population has that point). With collapse_runs=1
// and collapse_min_runs=1 the GA has its whole share.
TEST(Hybrid, CollapsedSearchRunsAgainWhenItFindsNoFeasiblePoint) {
  const TrajectoryProblem p(suite_instance("obstacles/k3/2"));
  RunOptions o = one_thread_run(4000);
  o.seed = 2;
  const Result r = hybrid_with(p, o, {{"collapse_share", "0.08"}, {"collapse_min_runs", "1"}});
  ASSERT_GE(r.stages.size(), 3u);
  const Result &first = r.stages[0], &second = r.stages[1], &ga = r.stages[2];
  ASSERT_EQ(first.solver, "pagmo:de (collapsed first segment)");
  ASSERT_FALSE(std::isfinite(p.criteria(first.x.data()).fitness))
      << "the premise: the first run finds no feasible point; " << r.message;
  EXPECT_FALSE(std::isfinite(first.f));
  ASSERT_EQ(second.solver, "pagmo:de (collapsed first segment)");
  EXPECT_TRUE(std::isfinite(p.criteria(second.x.data()).fitness));
  EXPECT_EQ(second.f, p.criteria(second.x.data()).fitness);
  EXPECT_NE(first.x, second.x);
  for (const Problem::Pin& pin : p.collapsed_start()) {
    EXPECT_EQ(first.x[pin.gene], pin.value);
    EXPECT_EQ(second.x[pin.gene], pin.value);
  }
  const long share = static_cast<long>(0.08 * 4000);
  EXPECT_LE(first.calls.total(), share);
  EXPECT_LE(second.calls.total(), share);
  ASSERT_EQ(ga.solver, "ga");
  EXPECT_EQ(ga.calls.total(), static_cast<long>(0.3 * 4000) - second.calls.total() -
                                  (first.calls.total() - share));
  EXPECT_LE(ga.f, second.f);
  EXPECT_LE(r.calls.total(), o.budget + 50);  // the polish's last iteration may overrun

  expect_stage0_once(p, o, first, {{"collapse_runs", "1"}, {"collapse_min_runs", "1"}});
}

// Step 8: where the answer still exceeds a torque limit on the dense grid
// after steps 6 and 7, the best answer of an earlier stage that keeps every
// limit is the run's if its fitness is at most `fallback_within` (1%) higher.
// The case built here: payload/x2/1, seed 1, budget 4,000, with step 7 off
// (tighten=0) stands for a step 7 that found no budget left (payload/x2/3
// seed 4 of the suite bench at 19,000, docs/hybrid.md): the answer is over
// a limit and no slowing keeps it (the premise, checked with
// fallback_within=0), and the best answer within the limits among the
// stages' and the SLSQP niches' (by this test's own scan) is far higher.
// By default the answer stays; with fallback_within=1 (100%) it is that
// one: verified, within the limits, no worse than any of them. No call is
// added either way.
TEST(Hybrid, AnswerOverALimitThatNothingKeepsGivesWayToAnEarlierOneWithin) {
  const TrajectoryProblem p(suite_instance("payload/x2/1"));
  const RunOptions o = one_thread_run(4000);
  const Result off = hybrid_with(p, o, {{"tighten", "0"}, {"fallback_within", "0"}});
  ASSERT_GT(dense_peak(p, off.x), 1.0 + 1e-6) << "the premise: over a limit; " << off.message;
  ASSERT_TRUE(p.verify(off.x.data()).feasible);
  ASSERT_TRUE(p.within_limits(off.x.data(), 1.01).x.empty()) << "the premise: no slowing keeps it";
  // The best recorded answer within the limits, by this test's scan.
  std::vector<std::vector<double>> answers = off.candidates;
  for (const Result& s : off.stages) answers.push_back(s.x);
  double best_within = INFINITY;
  for (const std::vector<double>& x : answers)
    if (x.size() == off.x.size() && dense_peak(p, x) <= 1.0 && p.verify(x.data()).feasible)
      best_within = std::min(best_within, p.criteria(x.data()).fitness);
  ASSERT_TRUE(std::isfinite(best_within)) << "the premise: one within the limits";
  ASSERT_GT(best_within, 1.01 * off.f) << "the premise: more than 1% higher";

  const Result by_default = hybrid_with(p, o, {{"tighten", "0"}});
  EXPECT_EQ(by_default.x, off.x);
  const StageRecord* declined = record_of(by_default).stage(HybridStage::fallback);
  ASSERT_NE(declined, nullptr);
  EXPECT_EQ(declined->stopped, StageStop::declined);
  EXPECT_NEAR(record_of(by_default).kept_f, best_within, 1e-12 * best_within);
  EXPECT_EQ(record_of(by_default).fallback_answer_f, off.f);
  EXPECT_EQ(by_default.calls.total(), off.calls.total());

  const Result r = hybrid_with(p, o, {{"tighten", "0"}, {"fallback_within", "1"}});
  EXPECT_LE(dense_peak(p, r.x), 1.0) << r.message;
  EXPECT_TRUE(p.verify(r.x.data()).feasible);
  EXPECT_NEAR(r.f, p.criteria(r.x.data()).fitness, 1e-12 * r.f);
  EXPECT_LE(r.f, best_within);
  EXPECT_GT(r.f, off.f);
  const StageRecord* taken = record_of(r).stage(HybridStage::fallback);
  ASSERT_NE(taken, nullptr);
  EXPECT_EQ(taken->stopped, StageStop::done);
  EXPECT_EQ(taken->best, r.f);
  EXPECT_EQ(r.calls.total(), off.calls.total());
}

// The hybrid's record (Result::report) accounts for the run: its stages in
// the documented order, each stage's runs the sub-results it left in
// Result::stages (and the niches' refinements in Result::candidates), and
// their calls adding up to every call the problem's log counted; the
// solution.json of the run carries the same records.
TEST(Hybrid, StageRecordsAccountForEveryCall) {
  const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  const RunOptions o = one_thread_run(6000);
  const Result r = hybrid_with(p, o, {{"collapse_share", "0.08"}});  // the default, every stage
  const HybridRecord& h = record_of(r);
  long calls = 0;
  int last = -1;
  for (const StageRecord& st : h.stages) {
    calls += st.calls;
    EXPECT_GT(static_cast<int>(st.stage), last) << to_string(st.stage) << ": out of order";
    last = static_cast<int>(st.stage);
    EXPECT_GE(st.wall_time_s, 0.0);
  }
  EXPECT_EQ(calls, r.calls.total());
  auto results_named = [&](const std::string& solver) {
    return static_cast<long>(std::count_if(r.stages.begin(), r.stages.end(),
                                           [&](const Result& s) { return s.solver == solver; }));
  };
  ASSERT_NE(h.stage(HybridStage::collapse), nullptr);
  EXPECT_EQ(h.stage(HybridStage::collapse)->runs, results_named("pagmo:de (collapsed first segment)"));
  EXPECT_EQ(h.stage(HybridStage::ga)->runs, results_named("ga"));
  EXPECT_EQ(h.stage(HybridStage::cmaes)->runs, results_named("pagmo:cmaes"));
  EXPECT_EQ(h.stage(HybridStage::niches)->runs, static_cast<long>(r.candidates.size()));
  EXPECT_EQ(h.stage(HybridStage::polish) != nullptr, results_named("ipopt") == 1);
  for (const Result& s : r.stages) {
    if (s.solver == "ga") {
      EXPECT_EQ(h.stage(HybridStage::ga)->best, s.f);
    }
  }
  const nlohmann::ordered_json j = solution_json(p, "paper-obstacle", "hybrid", o.seed, r);
  ASSERT_TRUE(j.contains("hybrid"));
  ASSERT_EQ(j["hybrid"]["stages"].size(), h.stages.size());
  for (size_t k = 0; k < h.stages.size(); ++k) {
    EXPECT_EQ(j["hybrid"]["stages"][k]["stage"], to_string(h.stages[k].stage));
    EXPECT_EQ(j["hybrid"]["stages"][k]["calls"], h.stages[k].calls);
  }
}

// The hybrid's cost cap (cost_cap, in fitness-equivalents per call of the
// budget): the oracle is the cost of the run's calls by kind at the nominal
// weights, computed here (fitness and smooth-value calls 1, a derivative call
// 2 + 0.1 x genes). A cap far above a run's cost is the run itself, bit for
// bit; a cap under it stops the SLSQP runs, and the bound follows from the
// rule by hand: when the cap stops them, the cost so far, the calls they may
// still make at the derivative's cost, and the polish's share at the mean of
// the two kinds' costs are at most the cap; the polish and the exact rounds
// then make at most that share's calls (each at most the derivative's cost),
// so the whole run costs at most cap + share x (w - 1) / 2, beside the few
// calls by which Ipopt may pass its budget (the 50 of ReachesTheBestKnownBasins).
TEST(Hybrid, CostCapStopsTheLocalRunsWithinItsNominalCost) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  const RunOptions o = one_thread_run(6000);
  const double w = 2 + 0.1 * p.dimension();
  auto nominal = [&](const CallCounts& c) {
    return static_cast<double>(c.fitness + c.penalized + c.smooth_value) +
           w * static_cast<double>(c.smooth_derivatives);
  };
  auto per_call = [&](double cost) { return std::to_string(cost / o.budget); };
  const Result open = hybrid_with(p, o, {{"cost_cap", "0"}});
  const double cost = nominal(open.calls);
  EXPECT_EQ(record_of(open).capped_at, -1);

  const Result above = hybrid_with(p, o, {{"cost_cap", per_call(10 * cost)}});
  EXPECT_EQ(above.x, open.x);
  EXPECT_EQ(above.calls, open.calls);

  const double cap = 0.8 * cost, share = 0.1 * o.budget;
  const Result capped = hybrid_with(p, o, {{"cost_cap", per_call(cap)}});
  const HybridRecord& cr = record_of(capped);
  EXPECT_GE(cr.capped_at, 0);
  ASSERT_NE(cr.stage(HybridStage::hops), nullptr);
  EXPECT_EQ(cr.stage(HybridStage::hops)->stopped, StageStop::cost_cap);
  EXPECT_LE(nominal(capped.calls), cap + share * (w - 1) / 2 + 50 * w);
  EXPECT_LT(nominal(capped.calls), cost);
  EXPECT_LT(capped.calls.total(), open.calls.total());
  // Its polish and exact rounds still run: the answer is verified.
  EXPECT_TRUE(p.verify(capped.x.data()).feasible) << capped.message;
  EXPECT_TRUE(std::isfinite(capped.f));
  std::printf("cost cap: uncapped %.0f, cap %.0f, capped %.0f (f %.4f against %.4f)\n", cost, cap,
              nominal(capped.calls), capped.f, open.f);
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

// A solver on the smooth form makes no paper-fitness calls of its own from a
// start point: its smooth points are scored by the log, uncounted.
TEST(Log, SmoothSolversAreNotChargedForScoring) {
  for (const char* solver :
       {"ceres:lbfgs", "ceres:bfgs", "ceres:ncg", "nlopt:LD_SLSQP", "nlopt:LD_MMA",
        "nlopt:LD_CCSAQ", "nlopt:LD_LBFGS", "nlopt:AUGLAG", "nlopt:LN_COBYLA", "nlopt:GN_ISRES",
        "pagmo:gaco", "ipopt"}) {
    const DiskRosenbrock p;
    const Result r = solve(solver, p, 500, 1, std::vector<double>{0.5, 0.5});
    const long own = std::string(solver) == "ipopt" ? 2 : 0;  // Ipopt's keep-start rule
    EXPECT_EQ(r.evaluations.fitness, own) << solver;
    EXPECT_EQ(r.calls.fitness + r.calls.penalized, own) << solver;
    EXPECT_GT(r.calls.smooth_value + r.calls.smooth_derivatives, 0) << solver;
    ASSERT_FALSE(r.history.empty()) << solver;
    EXPECT_TRUE(std::isfinite(r.history.back().best)) << solver;
    // Computed: its own calls, each distinct smooth point at most once, and
    // the answer once.
    EXPECT_LE(p.computed.load(), own + r.calls.smooth_value + r.calls.smooth_derivatives + 1)
        << solver;
  }
}

// The CPU stamps (HistoryPoint::cpu_seconds) follow the work: the oracle is
// the thread's CPU clock read by the problem itself as each call returns
// (the run has one thread), so the CPU time between two history points is
// the clock's between their calls, within the map's knots (2 ms) and the
// clock's jitter, even on a loaded machine, where the CPU time of equal
// calls varies by 15% (a ratio of calls to the whole failed there); stamps
// never decrease and never pass the run's CPU time.
TEST(Log, CpuStampsFollowTheWork) {
  class Burn : public Problem {
   public:
    std::string name() const override { return "burn"; }
    int dimension() const override { return 1; }
    const std::vector<double>& lower() const override { return lo_; }
    const std::vector<double>& upper() const override { return hi_; }
    int num_constraints() const override { return 0; }
    mutable std::vector<double> returned;  // the thread's CPU clock as each call returns

   protected:
    double evaluate_fitness(const double* x) const override {
      volatile double acc = 0;
      for (int i = 0; i < 40000; ++i) acc = acc + std::sqrt(i + x[0]);
      returned.push_back(thread_cpu_seconds());
      return x[0] + 0 * acc;
    }
    void evaluate_smooth(const double* x, double* obj, double* g, double*, double*) const override {
      *obj = x[0];
      if (g) g[0] = 1;
    }

   private:
    std::vector<double> lo_{0}, hi_{1};
  };
  const Burn p;
  const Result r = solve("random", p, 3000, 7);
  ASSERT_GT(r.history.size(), 3u);
  ASSERT_GT(r.cpu_time_s, 0.0);
  const long n = r.calls.total();
  ASSERT_GE(static_cast<long>(p.returned.size()), n);
  const HistoryPoint& first = r.history.front();
  double last = 0;
  for (const HistoryPoint& h : r.history) {
    EXPECT_GE(h.cpu_seconds, last);
    EXPECT_LE(h.cpu_seconds, r.cpu_time_s + 1e-9);
    ASSERT_GE(h.evaluations, 1);
    ASSERT_LE(h.evaluations, n);
    const double clock = p.returned[h.evaluations - 1] - p.returned[first.evaluations - 1];
    EXPECT_NEAR(h.cpu_seconds - first.cpu_seconds, clock, 0.003 + 0.01 * r.cpu_time_s)
        << "call " << h.evaluations << " of " << n;
    last = h.cpu_seconds;
  }
  // And the whole run's CPU time is the clock's over its calls.
  EXPECT_NEAR(r.cpu_time_s, p.returned[n - 1] - p.returned[0], 0.003 + 0.02 * r.cpu_time_s);
}

// A chain's history is the whole chain's, numbered from its first call;
// each stage's is its own, numbered from the stage's first call.
TEST(Log, ChainAndStageHistories) {
  const DiskRosenbrock p;
  const Result r = solve("ga>ipopt", p, 4000, 1);
  ASSERT_EQ(r.stages.size(), 2u);
  const Result& ga = r.stages[0];
  const Result& ip = r.stages[1];
  EXPECT_EQ(r.calls.total(), ga.calls.total() + ip.calls.total());
  EXPECT_EQ(ga.calls.fitness, 3600);
  for (const HistoryPoint& h : ip.history) EXPECT_LE(h.evaluations, ip.calls.total());
  // The chain's history holds the GA's improvements at the same calls, then
  // Ipopt's shifted by the GA's calls.
  size_t k = 0;
  for (const HistoryPoint& h : ga.history) {
    ASSERT_LT(k, r.history.size());
    EXPECT_EQ(r.history[k].evaluations, h.evaluations);
    EXPECT_EQ(r.history[k].best, h.best);
    ++k;
  }
  for (const HistoryPoint& h : ip.history) {
    if (h.best >= ga.history.back().best) continue;  // not an improvement of the chain
    ASSERT_LT(k, r.history.size());
    EXPECT_EQ(r.history[k].evaluations, h.evaluations + ga.calls.total());
    EXPECT_EQ(r.history[k].best, h.best);
    ++k;
  }
  EXPECT_EQ(k, r.history.size());
  EXPECT_EQ(r.stages[0].params.front().first, "population");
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
