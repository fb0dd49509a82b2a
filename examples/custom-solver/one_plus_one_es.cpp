// A new optimizer for armplan, written outside its source tree: a (1+1)
// evolution strategy with the 1/5th success rule, registered as "es" and run
// in a bench beside the paper's GA and armplan's ga>ipopt.
//
// What armplan does for it (Optimizer::minimize): checks the start point,
// resolves the budget, counts and logs every call the solver makes, times
// the run, scores the answer, verifies it on the dense grid in the bench;
// the solver only searches.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>

#include "adapters/solvers.hpp"
#include "bench/bench.hpp"

namespace {

using namespace armplan;

class OnePlusOneEs final : public Optimizer {
 public:
  std::string name() const override { return "es"; }
  long default_budget(const Problem&) const override { return 16200; }
  std::vector<ParamSpec> parameters() const override {
    return {ParamSpec::real("sigma", 0.2, 1e-6, 1, "initial step, as a fraction of each gene's range")};
  }

 protected:
  Outcome run(const Problem& p, const RunContext& ctx) const override {
    const int n = p.dimension();
    std::mt19937_64 rng(ctx.seed);
    std::normal_distribution<double> normal;
    std::vector<double> x(n), y(n);
    if (ctx.x0) {
      x = *ctx.x0;
    } else {
      for (int i = 0; i < n; ++i)
        x[i] = std::uniform_real_distribution<double>(p.lower()[i], p.upper()[i])(rng);
    }
    // The penalized fitness: finite everywhere, graded towards feasibility.
    double fx = p.penalized_fitness(x.data());
    double sigma = params().real("sigma");
    while (ctx.used() < ctx.budget && sigma > 1e-12) {
      for (int i = 0; i < n; ++i)
        y[i] = std::clamp(x[i] + sigma * (p.upper()[i] - p.lower()[i]) * normal(rng), p.lower()[i],
                          p.upper()[i]);
      const double fy = p.penalized_fitness(y.data());
      const bool success = fy <= fx;
      if (success) {
        x.swap(y);
        fx = fy;
      }
      sigma *= success ? std::exp(0.8) : std::exp(-0.2);  // 1/5th rule: stable at 20% successes
    }
    Outcome out;
    out.x = x;
    out.status = ctx.used() >= ctx.budget ? Status::budget_exhausted : Status::converged;
    out.message = "step " + std::to_string(sigma);
    return out;
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: custom_solver OUT_FOLDER [SEEDS]\n";
    return 2;
  }
  try {
    armplan::register_solver("es", "(1+1)-ES with the 1/5th success rule (examples/custom-solver)",
                             [](const std::string&) { return std::make_unique<OnePlusOneEs>(); });
    armplan::bench::Config c;
    c.scenarios = {"paper-free", "paper-obstacle"};
    c.solvers = {"ga", "es"};
    if (armplan::default_registry().contains("ipopt")) c.solvers.push_back("es>ipopt");
    c.seeds = argc > 2 ? std::stoi(argv[2]) : 5;
    c.budget = 16200;
    c.out = argv[1];
    armplan::bench::run(c, std::cerr);
    std::ifstream summary(c.out + "/summary.md");
    std::cout << summary.rdbuf();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "custom_solver: " << e.what() << "\n";
    return 2;
  }
}
