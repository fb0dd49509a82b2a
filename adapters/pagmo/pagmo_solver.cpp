#include "adapters/pagmo/pagmo_solver.hpp"

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/gaco.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include <chrono>
#include <cmath>
#include <memory>

#include "optimizers/smooth_tools.hpp"
#include "problem/scenario.hpp"

namespace armplan {
namespace {

struct Shared {
  const Problem* problem = nullptr;
  bool constrained = false;
  std::unique_ptr<BestTracker> tracker;
};

// pagmo's user-defined problem: a view of the armplan problem.
struct Udp {
  std::shared_ptr<Shared> s;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const Problem& p = *s->problem;
    if (!s->constrained) {
      double exact;
      const double f = p.penalized_fitness(x.data(), &exact);
      s->tracker->observe(x.data(), exact);
      return {f};
    }
    pagmo::vector_double out(1 + p.num_constraints());
    p.smooth(x.data(), &out[0], nullptr, &out[1], nullptr);
    double viol = 0;
    for (size_t i = 1; i < out.size(); ++i) viol = std::max(viol, out[i]);
    s->tracker->observe_smooth(x.data(), out[0], viol);
    return out;
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {s->problem->lower(), s->problem->upper()};
  }
  pagmo::vector_double::size_type get_nic() const {
    return s->constrained ? s->problem->num_constraints() : 0;
  }
  std::string get_name() const { return "armplan:" + s->problem->name(); }
};

class PagmoSolver final : public Optimizer {
 public:
  explicit PagmoSolver(std::string algo) : algo_(std::move(algo)) {}
  std::string name() const override { return "pagmo:" + algo_; }
  long default_budget(const Problem&) const override { return 16200; }

  Result minimize(const Problem& problem, const RunOptions& o) const override {
    const auto t0 = std::chrono::steady_clock::now();
    const EvalCounts before = problem.counts();
    const long budget = o.budget > 0 ? o.budget : default_budget(problem);
    const long default_pop = (algo_ == "cmaes" || algo_ == "xnes") ? 20 : algo_ == "gaco" ? 64 : 50;
    const long pop = std::max(2L, std::min(budget, param_integer(o, "population", default_pop)));
    const unsigned gens = static_cast<unsigned>(std::max(1L, (budget - pop) / pop));
    const unsigned seed = static_cast<unsigned>(o.seed);

    auto shared = std::make_shared<Shared>();
    shared->problem = &problem;
    shared->constrained = algo_ == "gaco";
    shared->tracker = std::make_unique<BestTracker>(problem);

    pagmo::algorithm algo = make(gens, seed, static_cast<unsigned>(pop));
    pagmo::problem prob{Udp{shared}};
    pagmo::population population(prob, o.x0 ? pop - 1 : pop, seed);
    if (o.x0) {
      std::vector<double> x = *o.x0;
      for (size_t i = 0; i < x.size(); ++i)
        x[i] = std::clamp(x[i], problem.lower()[i], problem.upper()[i]);
      population.push_back(x);
    }
    population = algo.evolve(population);

    Result r;
    r.solver = name();
    r.budget = budget;
    shared->tracker->fill(r);
    if (r.x.empty()) {
      r.x = population.champion_x();
      r.f = problem.fitness(r.x.data());
    }
    r.status = std::isfinite(r.f) ? Status::budget_exhausted : Status::infeasible;
    r.message = "pagmo " + algo.get_name() + ", population " + std::to_string(pop) + ", " +
                std::to_string(gens) + " generations";
    r.evaluations = problem.counts() - before;
    r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

 private:
  pagmo::algorithm make(unsigned gens, unsigned seed, unsigned pop) const {
    if (algo_ == "sga") return pagmo::algorithm{pagmo::sga(gens, .90, 1., .02, 1., 2u, "exponential", "polynomial", "tournament", seed)};
    if (algo_ == "de") return pagmo::algorithm{pagmo::de(gens, 0.8, 0.9, 2u, 1e-6, 1e-6, seed)};
    if (algo_ == "sade") return pagmo::algorithm{pagmo::sade(gens, 2u, 1u, 1e-6, 1e-6, false, seed)};
    if (algo_ == "cmaes")
      return pagmo::algorithm{pagmo::cmaes(gens, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, false, true, seed)};
    if (algo_ == "pso") return pagmo::algorithm{pagmo::pso(gens, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, seed)};
    if (algo_ == "xnes")
      return pagmo::algorithm{pagmo::xnes(gens, -1, -1, -1, -1, 1e-6, 1e-6, false, true, seed)};
    // gaco
    return pagmo::algorithm{pagmo::gaco(gens, std::min(63u, pop), 1.0, 0., 0.01, 1u, 7u, 100000u, 100000u, 0., false, seed)};
  }
  std::string algo_;
};

}  // namespace

void register_pagmo(Registry& registry) {
  for (const char* a : {"sga", "de", "sade", "cmaes", "pso", "xnes", "gaco"}) {
    const std::string name = std::string("pagmo:") + a;
    registry.add(name,
                 std::string("pagmo2 ") + a +
                     (std::string(a) == "gaco" ? " (constrained form)" : " (paper fitness)"),
                 {name}, [a](const std::string&) { return std::make_unique<PagmoSolver>(a); });
  }
}

}  // namespace armplan
