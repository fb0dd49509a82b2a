// The paper's GA: reproducible across thread counts, elitist, exact budget,
// and better than pure random sampling with the same number of evaluations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "adapters/solvers.hpp"
#include "ga/ga.hpp"
#include "problem/trajectory_problem.hpp"

using namespace armplan;

namespace {
Result run(const std::string& solver, const std::string& scenario, std::uint64_t seed,
           int threads, long budget = 0) {
  const TrajectoryProblem p(*builtin_scenario(scenario));
  RunOptions o;
  o.seed = seed;
  o.threads = threads;
  o.budget = budget;
  return default_registry().create(solver)->minimize(p, o);
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

TEST(GA, SameSeedSameResultWhateverTheThreads) {
  const Result a = run("ga", "paper-obstacle", 3, 1, 4200);
  const Result b = run("ga", "paper-obstacle", 3, 2, 4200);
  ASSERT_EQ(a.x.size(), 9u);
  EXPECT_EQ(a.x, b.x);  // bit for bit
  EXPECT_EQ(a.f, b.f);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t k = 0; k < a.history.size(); ++k) EXPECT_EQ(a.history[k].best, b.history[k].best);
  const Result c = run("ga", "paper-obstacle", 4, 2, 4200);
  EXPECT_NE(a.x, c.x);
}

TEST(GA, PaperBudgetElitismAndHistory) {
  const Result r = run("ga", "paper-free", 1, 2);
  EXPECT_EQ(r.evaluations.fitness, 16200);  // 200 + 80 x 200
  EXPECT_EQ(r.budget, 16200);
  ASSERT_EQ(r.history.size(), 81u);        // initial population + 80 generations
  EXPECT_EQ(r.history.front().evaluations, 200);
  EXPECT_EQ(r.history.back().evaluations, 16200);
  for (size_t k = 1; k < r.history.size(); ++k) {
    EXPECT_LE(r.history[k].best, r.history[k - 1].best);  // never rises
    EXPECT_EQ(r.history[k].evaluations - r.history[k - 1].evaluations, 200);
    EXPECT_GE(r.history[k].mean, r.history[k].best * (1 - 1e-12));  // a converged population: sum rounding
  }
  EXPECT_EQ(r.history.back().best, r.f);
  // The reported f is the paper fitness of the reported x.
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  EXPECT_EQ(p.criteria(r.x.data()).fitness, r.f);
  EXPECT_FALSE(r.candidates.empty());
  EXPECT_EQ(r.candidates.front(), r.x);
}

TEST(GA, OddBudgetUsedExactly) {
  const Result r = run("ga", "paper-free", 2, 1, 1234);
  EXPECT_EQ(r.evaluations.fitness, 1234);
  EXPECT_EQ(r.history.back().evaluations, 1234);
}

TEST(GA, BeatsRandomSamplingOnBothScenarios) {
  for (const std::string scenario : {"paper-free", "paper-obstacle"}) {
    const TrajectoryProblem p(*builtin_scenario(scenario));
    std::vector<double> ga, rnd;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const Result g = run("ga", scenario, seed, 2);
      const Result r = run("random", scenario, seed, 2);
      EXPECT_EQ(r.evaluations.fitness, 16200);
      ASSERT_TRUE(std::isfinite(g.f)) << scenario << " seed " << seed;
      const Verification v = p.verify(g.x.data());
      EXPECT_EQ(v.samples, 3999);
      EXPECT_TRUE(std::isfinite(v.peak_torque_ratio));
      ga.push_back(g.f);
      rnd.push_back(r.f);
    }
    EXPECT_LT(median(ga), median(rnd)) << scenario;
    std::printf("%s: GA median %.3f, random median %.3f\n", scenario.c_str(), median(ga),
                median(rnd));
  }
}

TEST(GA, InvalidOptions) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  RunOptions o;
  o.params["pc"] = "1.5";
  EXPECT_THROW(GeneticAlgorithm().minimize(p, o), InputError);
  o.params = {{"population", "abc"}};
  EXPECT_THROW(GeneticAlgorithm().minimize(p, o), InputError);
}
