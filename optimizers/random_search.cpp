// Pure random sampling: `budget` points uniform in the bounds, the best kept.
// The baseline every optimizer must beat.
#include <chrono>
#include <cmath>

#include "optimizers/parallel.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/rng.hpp"

namespace armplan {
namespace {

class RandomSearch final : public Optimizer {
 public:
  std::string name() const override { return "random"; }
  long default_budget(const Problem&) const override { return 16200; }

  Result minimize(const Problem& problem, const RunOptions& o) const override {
    const auto t0 = std::chrono::steady_clock::now();
    const EvalCounts before = problem.counts();
    const long budget = o.budget > 0 ? o.budget : default_budget(problem);
    const int dim = problem.dimension();
    Rng rng(o.seed);
    Result r;
    r.solver = name();
    r.budget = budget;
    const long batch = 1000;
    long used = 0;
    if (o.x0) {
      r.x = *o.x0;
      r.f = problem.fitness(r.x.data());
      ++used;
      r.history.push_back({used, r.f});
    }
    while (used < budget) {
      const long count = std::min(batch, budget - used);
      std::vector<std::vector<double>> xs(count, std::vector<double>(dim));
      for (auto& x : xs)
        for (int i = 0; i < dim; ++i) x[i] = rng.uniform(problem.lower()[i], problem.upper()[i]);
      const std::vector<double> f = evaluate_fitness_batch(problem, xs, o.threads);
      for (long k = 0; k < count; ++k) {
        ++used;
        if (f[k] < r.f || r.x.empty()) {
          r.f = f[k];
          r.x = xs[k];
          r.history.push_back({used, r.f});
        }
      }
    }
    r.status = std::isfinite(r.f) ? Status::budget_exhausted : Status::infeasible;
    r.message = "sampled " + std::to_string(used) + " points";
    r.evaluations = problem.counts() - before;
    r.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
};

}  // namespace

void register_random_search(Registry& registry) {
  registry.add("random", "uniform random sampling in the bounds (baseline)", {"random"},
               [](const std::string&) { return std::make_unique<RandomSearch>(); });
}

}  // namespace armplan
