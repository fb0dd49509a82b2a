// The evaluation log as solvers see it: smooth-form points scored outside
// the run, CPU stamps, the histories of a chain and its stages.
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
