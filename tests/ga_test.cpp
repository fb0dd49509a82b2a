// The paper's GA: reproducible across thread counts, elitist, exact budget,
// and better than pure random sampling with the same number of evaluations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "armplan/solvers/solvers.hpp"
#include "armplan/ga/ga.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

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
  // The log numbers a batch in input order: the same history, call for call.
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t k = 0; k < a.history.size(); ++k) {
    EXPECT_EQ(a.history[k].evaluations, b.history[k].evaluations);
    EXPECT_EQ(a.history[k].best, b.history[k].best);
    EXPECT_EQ(a.history[k].feasible, b.history[k].feasible);
  }
  const Result c = run("ga", "paper-obstacle", 4, 2, 4200);
  EXPECT_NE(a.x, c.x);
}

namespace {
// Forwards to a TrajectoryProblem and records every fitness point in the
// order the evaluations happen (run it on one thread).
class Recording final : public Problem {
 public:
  explicit Recording(const TrajectoryProblem& base) : base_(base) {}
  std::string name() const override { return base_.name(); }
  int dimension() const override { return base_.dimension(); }
  const std::vector<double>& lower() const override { return base_.lower(); }
  const std::vector<double>& upper() const override { return base_.upper(); }
  int num_constraints() const override { return base_.num_constraints(); }
  mutable std::vector<std::vector<double>> points;

 protected:
  double evaluate_fitness(const double* x) const override {
    points.emplace_back(x, x + dimension());
    return base_.criteria(x).fitness;
  }
  void evaluate_smooth(const double*, double*, double*, double*, double*) const override {
    throw std::logic_error("the GA uses the paper fitness only");
  }

 private:
  const TrajectoryProblem& base_;
};
}  // namespace

// Each improvement of the best-so-far is in the history at the exact call
// that made it: the oracle re-evaluates the recorded points in call order.
TEST(GA, HistoryAtTheExactCallOfEachImprovement) {
  const TrajectoryProblem base(*builtin_scenario("paper-obstacle"));
  const Recording p(base);
  RunOptions o;
  o.seed = 5;
  o.threads = 1;
  o.budget = 3000;
  const Result r = default_registry().create("ga")->minimize(p, o);
  // 3000 counted calls, then the uncounted scoring of the answer.
  ASSERT_EQ(p.points.size(), 3001u);
  EXPECT_EQ(p.points.back(), r.x);
  EXPECT_EQ(r.calls.total(), 3000);
  EXPECT_EQ(r.evaluations.fitness, 3000);
  std::vector<HistoryPoint> expected;
  double best = INFINITY;
  for (size_t k = 0; k < 3000; ++k) {
    const double f = base.criteria(p.points[k].data()).fitness;
    if (f < best) {
      best = f;
      expected.push_back({static_cast<long>(k + 1), f, false, {}});
    }
  }
  ASSERT_EQ(r.history.size(), expected.size());
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(r.history[k].evaluations, expected[k].evaluations) << k;
    EXPECT_EQ(r.history[k].best, expected[k].best) << k;
    EXPECT_EQ(r.history[k].calls.fitness, expected[k].evaluations);
  }
  // Improvements happen inside generations, not only at their ends: the GA
  // used to be recorded at multiples of 200 (after the initial 200).
  bool inside = false;
  for (const HistoryPoint& h : r.history) inside = inside || (h.evaluations % 200 != 0);
  EXPECT_TRUE(inside);
  // Elitist: the answer is the best point ever evaluated.
  EXPECT_EQ(r.f, best);
}

TEST(GA, PaperBudgetAndElitism) {
  const Result r = run("ga", "paper-free", 1, 2);
  EXPECT_EQ(r.evaluations.fitness, 16200);  // 200 + 80 x 200
  EXPECT_EQ(r.calls.fitness, 16200);
  EXPECT_EQ(r.calls.total(), 16200);
  EXPECT_EQ(r.budget, 16200);
  ASSERT_FALSE(r.history.empty());
  EXPECT_LE(r.history.back().evaluations, 16200);
  for (size_t k = 1; k < r.history.size(); ++k) {
    EXPECT_LT(r.history[k].best, r.history[k - 1].best);  // improvements only
    EXPECT_GT(r.history[k].evaluations, r.history[k - 1].evaluations);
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
  EXPECT_EQ(r.calls.total(), 1234);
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
      ga.push_back(g.f);
      rnd.push_back(r.f);
    }
    EXPECT_LT(median(ga), median(rnd)) << scenario;
    std::printf("%s: GA median %.3f, random median %.3f\n", scenario.c_str(), median(ga),
                median(rnd));
  }
}

TEST(GA, InvalidOptions) {
  GeneticAlgorithm ga;
  EXPECT_THROW(ga.configure({{"pc", "1.5"}}), InputError);
  EXPECT_THROW(ga.configure({{"population", "abc"}}), InputError);
  EXPECT_THROW(ga.configure({{"population", "4294967298"}}), InputError);  // no wrap to 2
  EXPECT_THROW(ga.configure({{"populaton", "100"}}), InputError);
  EXPECT_EQ(ga.options().population, 200);  // a failed configure changes nothing
}

// The constructor's options are the declared defaults; a parameter given
// later overrides only its own key (they used to be dropped).
TEST(GA, ConstructorOptionsSurviveParameters) {
  GaOptions g;
  g.population = 50;
  g.generations = 10;
  GeneticAlgorithm ga(g);
  ga.configure({{"pm", "0.1"}});
  EXPECT_EQ(ga.options().population, 50);
  EXPECT_EQ(ga.options().generations, 10);
  EXPECT_EQ(ga.options().mutation_probability, 0.1);
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  EXPECT_EQ(ga.default_budget(p), 50 + 10 * 50);
  RunOptions o;
  const Result r = ga.minimize(p, o);
  EXPECT_EQ(r.calls.fitness, 550);
}

// kernel=simd: the same contract with generations evaluated in SIMD lanes:
// the budget kept exactly, the reported f the exact paper fitness of x, the
// history non-increasing, reproducible by seed and thread count; and no worse
// than the exact kernel's runs by more than chance (median of 5 seeds within
// 3%: the kernels differ in the last bits, so runs may take other paths).
TEST(GA, SimdKernelKeepsTheContract) {
  const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  std::vector<double> exact_f, simd_f;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    GeneticAlgorithm ga;
    ga.configure({{"kernel", "simd"}});
    RunOptions o;
    o.seed = seed;
    o.budget = 4000;
    o.threads = 2;
    const Result a = ga.minimize(p, o);
    o.threads = 1;
    const Result b = ga.minimize(p, o);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.calls.fitness, 4000);
    EXPECT_EQ(a.f, p.fitness(a.x.data()));
    for (size_t k = 1; k < a.history.size(); ++k) EXPECT_LE(a.history[k].best, a.history[k - 1].best);
    simd_f.push_back(a.f);
    exact_f.push_back(run("ga", "paper-obstacle", seed, 1, 4000).f);
  }
  EXPECT_LE(median(simd_f), 1.03 * median(exact_f));
}
