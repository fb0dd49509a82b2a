// Pure random sampling: `budget` points uniform in the bounds, the best kept.
// The baseline every optimizer must beat.
#include <cmath>

#include "armplan/optimizers/registry.hpp"
#include "util/rng.hpp"

namespace armplan {
namespace {

class RandomSearch final : public Optimizer {
 public:
  std::string name() const override { return "random"; }
  long default_budget(const Problem&) const override { return 16200; }

 protected:
  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    const int dim = problem.dimension();
    Rng rng(ctx.seed);
    Outcome out;
    double best = INFINITY;
    long used = 0;
    if (ctx.x0) {
      out.x = *ctx.x0;
      best = problem.fitness(out.x.data());
      ++used;
    }
    const long batch = 1000;
    while (used < ctx.budget) {
      const long count = std::min(batch, ctx.budget - used);
      std::vector<std::vector<double>> xs(count, std::vector<double>(dim));
      for (auto& x : xs)
        for (int i = 0; i < dim; ++i) x[i] = rng.uniform(problem.lower()[i], problem.upper()[i]);
      const std::vector<double> f = problem.fitness_batch(xs, ctx.threads);
      used += count;
      for (long k = 0; k < count; ++k)
        if (f[k] < best || out.x.empty()) {
          best = f[k];
          out.x = xs[k];
        }
    }
    out.status = Status::budget_exhausted;
    out.message = "sampled " + std::to_string(used) + " points";
    return out;
  }
};

}  // namespace

void register_random_search(Registry& registry) {
  registry.add("random", "uniform random sampling in the bounds (baseline)", {"random"},
               [](const std::string&) { return std::make_unique<RandomSearch>(); });
}

}  // namespace armplan
