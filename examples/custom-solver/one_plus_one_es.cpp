// A new optimizer for armplan, written outside its source tree: a (1+1)
// evolution strategy with the 1/5th success rule, restarted from a random
// point when its step has shrunk away, registered as "es" and run in a bench
// beside the paper's GA (and, with Ipopt built, as es>ipopt).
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

#include <armplan/armplan.hpp>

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
    auto random_point = [&] {
      std::vector<double> x(n);
      for (int i = 0; i < n; ++i)
        x[i] = std::uniform_real_distribution<double>(p.lower()[i], p.upper()[i])(rng);
      return x;
    };
    std::vector<double> x = ctx.x0 ? *ctx.x0 : random_point(), y(n);
    // The penalized fitness: finite everywhere, graded towards feasibility.
    double fx = p.penalized_fitness(x.data());
    std::vector<double> best = x;
    double best_f = fx, sigma = params().real("sigma");
    int restarts = 0;
    while (ctx.used() < ctx.budget) {
      if (sigma < 1e-8) {  // converged here: start again elsewhere
        x = random_point();
        fx = p.penalized_fitness(x.data());
        sigma = params().real("sigma");
        ++restarts;
        continue;
      }
      for (int i = 0; i < n; ++i)
        y[i] = std::clamp(x[i] + sigma * (p.upper()[i] - p.lower()[i]) * normal(rng), p.lower()[i],
                          p.upper()[i]);
      const double fy = p.penalized_fitness(y.data());
      const bool success = fy <= fx;
      if (success) {
        x.swap(y);
        fx = fy;
        if (fx < best_f) {
          best_f = fx;
          best = x;
        }
      }
      sigma *= success ? std::exp(0.8) : std::exp(-0.2);  // 1/5th rule: stable at 20% successes
    }
    Outcome out;
    out.x = best;
    out.status = Status::budget_exhausted;
    out.message = std::to_string(restarts) + " restarts";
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
