#include "solvers/pagmo/pagmo_solver.hpp"

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/gaco.hpp>
#include <pagmo/algorithms/moead.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include <cmath>
#include <memory>

#include "armplan/solvers/solvers.hpp"
#include "armplan/optimizers/registry.hpp"

namespace armplan {
namespace {

// pagmo's user-defined problem: a view of the armplan problem.
struct Udp {
  const Problem* problem = nullptr;
  bool constrained = false;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    if (!constrained) return {problem->penalized_fitness(x.data())};
    pagmo::vector_double out(1 + problem->num_constraints());
    problem->smooth(x.data(), &out[0], nullptr, &out[1], nullptr);
    return out;
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {problem->lower(), problem->upper()};
  }
  pagmo::vector_double::size_type get_nic() const {
    return constrained ? problem->num_constraints() : 0;
  }
  std::string get_name() const { return "armplan:" + problem->name(); }
};

// Two objectives of a box-bounded vector, for pagmo's multi-objective
// algorithms.
struct TwoObjectives {
  const std::function<std::array<double, 2>(const double*)>* objectives = nullptr;
  std::vector<double> lower, upper;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const std::array<double, 2> f = (*objectives)(x.data());
    return {f[0], f[1]};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {lower, upper}; }
  pagmo::vector_double::size_type get_nobj() const { return 2; }
  std::string get_name() const { return "armplan:two-objectives"; }
};

class PagmoSolver final : public Optimizer {
 public:
  explicit PagmoSolver(std::string algo) : algo_(std::move(algo)) {}
  std::string name() const override { return "pagmo:" + algo_; }
  long default_budget(const Problem&) const override { return 16200; }
  std::vector<ParamSpec> parameters() const override {
    const long fallback = (algo_ == "cmaes" || algo_ == "xnes") ? 20 : algo_ == "gaco" ? 64 : 50;
    std::vector<ParamSpec> specs = {
        ParamSpec::integer("population", fallback, min_population(), 1'000'000,
                           "population size (generations: budget / population - 1)")};
    if (algo_ == "de") {
      specs.push_back(ParamSpec::integer("variant", 2, 1, 10,
                                         "pagmo's mutation variant: 1 best/1/exp, 2 rand/1/exp, ... "
                                         "6 best/1/bin, 7 rand/1/bin, ... 10 rand/2/bin"));
      specs.push_back(ParamSpec::real("F", 0.8, 0, 2, "the weight of the difference vectors"));
      specs.push_back(ParamSpec::real("CR", 0.9, 0, 1, "the crossover probability"));
    }
    return specs;
  }

 protected:
  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    const long pop = std::min<long>(ctx.budget, params().integer("population"));
    if (pop < min_population())
      throw InputError("solver '" + name() + "': budget " + std::to_string(ctx.budget) +
                       " is below its smallest population, " + std::to_string(min_population()));
    const unsigned gens = static_cast<unsigned>(std::max(1L, (ctx.budget - pop) / pop));
    pagmo::algorithm algo = make(gens, static_cast<unsigned>(pop));
    algo.set_seed(static_cast<unsigned>(ctx.seed));
    pagmo::problem prob{Udp{&problem, algo_ == "gaco"}};
    pagmo::population population(prob, ctx.x0 ? pop - 1 : pop,
                                 static_cast<unsigned>(ctx.seed));
    if (ctx.x0) population.push_back(*ctx.x0);
    population = algo.evolve(population);
    Outcome out;
    out.x = population.champion_x();
    out.status = Status::budget_exhausted;
    out.message = "pagmo " + algo.get_name() + ", population " + std::to_string(pop) + ", " +
                  std::to_string(gens) + " generations";
    return out;
  }

 private:
  // pagmo's own lower limits (it throws below them).
  long min_population() const {
    if (algo_ == "de" || algo_ == "cmaes" || algo_ == "xnes") return 5;
    if (algo_ == "sade") return 7;
    return 2;
  }
  // pagmo's defaults, but for the generations, gaco's kernel (at most the
  // population) and force_bounds for cmaes and xnes (the problem is undefined
  // outside its bounds; their constructors take it after every other setting,
  // restated here at pagmo's default values).
  pagmo::algorithm make(unsigned gens, unsigned pop) const {
    if (algo_ == "sga") return pagmo::algorithm{pagmo::sga(gens)};
    if (algo_ == "de")
      return pagmo::algorithm{pagmo::de(gens, params().real("F"), params().real("CR"),
                                        static_cast<unsigned>(params().integer("variant")))};
    if (algo_ == "sade") return pagmo::algorithm{pagmo::sade(gens)};
    if (algo_ == "cmaes")
      return pagmo::algorithm{pagmo::cmaes(gens, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, false, true)};
    if (algo_ == "pso") return pagmo::algorithm{pagmo::pso(gens)};
    if (algo_ == "xnes")
      return pagmo::algorithm{pagmo::xnes(gens, -1, -1, -1, -1, 1e-6, 1e-6, false, true)};
    return pagmo::algorithm{pagmo::gaco(gens, std::min(63u, pop))};
  }
  std::string algo_;
};

}  // namespace

std::vector<std::vector<double>> evolve_two_objectives(
    const std::string& algorithm, const std::vector<double>& lower,
    const std::vector<double>& upper,
    const std::function<std::array<double, 2>(const double*)>& objectives, long evaluations,
    int population, std::uint64_t seed) {
  if (algorithm != "nsga2" && algorithm != "moead")
    throw InputError("multi-objective algorithm '" + algorithm + "': expected nsga2 or moead");
  if (population < 8 || (algorithm == "nsga2" && population % 4 != 0))
    throw InputError("multi-objective '" + algorithm + "': population " +
                     std::to_string(population) + " (at least 8; nsga2: a multiple of 4)");
  const unsigned gens =
      static_cast<unsigned>(std::max(1L, (evaluations - population) / population));
  const unsigned s = static_cast<unsigned>(seed);
  pagmo::algorithm algo = algorithm == "nsga2"
                              ? pagmo::algorithm{pagmo::nsga2(gens, 0.95, 10., 0.01, 50., s)}
                              : pagmo::algorithm{pagmo::moead(gens, "grid", "tchebycheff",
                                                              std::min<unsigned>(20u, population - 1),
                                                              1.0, 0.5, 20., 0.9, 2u, true, s)};
  pagmo::problem prob{TwoObjectives{&objectives, lower, upper}};
  pagmo::population pop(prob, static_cast<pagmo::population::size_type>(population), s);
  pop = algo.evolve(pop);
  return {pop.get_x().begin(), pop.get_x().end()};
}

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
