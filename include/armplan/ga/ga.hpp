// The paper's genetic algorithm (section 4 and 6), configurable, with the
// paper's settings as defaults.
//
// Real coding; the initial population is uniform in the gene bounds (a start
// point, when given, replaces its first member). One generation makes
// `offspring` children (default: the population size, 200): pairs of parents
// are each chosen by a k-tournament (k = 5); with probability P_c per pair a
// single cut point between genes is drawn and the tails are swapped; each
// gene of each child is then, with probability P_m, reset uniformly in its
// range. The children are evaluated (in parallel) and replace the worst
// members: population and children are merged and the best `population`
// kept (ties keep the older member), so the best is never lost
// (non-generational, elitist). A run evaluates population + generations x
// offspring chromosomes: 200 + 80 x 200 = 16,200 with the defaults; a budget
// sets the number of generations, the last one cut short to fit exactly.
//
// Reproducible: all random draws happen on one thread in a fixed order, so a
// seed gives the same result bit for bit whatever the number of threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "armplan/optimizers/optimizer.hpp"
#include "armplan/optimizers/registry.hpp"

namespace armplan {

struct GaOptions {
  int population = 200;
  int generations = 80;
  int offspring = 0;  // per generation; 0: the population size
  int tournament = 5;
  double crossover_probability = 0.8;   // per pair
  double mutation_probability = 0.05;   // per gene
  // Evaluate each generation with Problem::fitness_batch's SIMD kernel
  // (AVX2/AVX-512 lanes; fitness equal to ~1e-15, not bit for bit, so a run
  // may take another path than the exact kernel's run of the same seed).
  bool simd = false;
  // Fails with a message naming the field and the value when invalid.
  bool is_valid(std::string* error) const;
  int offspring_per_generation() const { return offspring > 0 ? offspring : population; }
  long evaluations() const {
    return population + static_cast<long>(generations) * offspring_per_generation();
  }
};

// The GA's options are its declared parameters: population, generations,
// offspring, tournament, pc, pm, kernel (exact or simd), with the constructor's options as their
// defaults; configure() overrides only the keys it is given. A budget sets
// the number of generations.
class GeneticAlgorithm final : public Optimizer {
 public:
  explicit GeneticAlgorithm(GaOptions options = {}) : options_(options) {}
  std::string name() const override { return "ga"; }
  long default_budget(const Problem&) const override { return options().evaluations(); }
  std::vector<ParamSpec> parameters() const override;
  // The options in force: the constructor's, overridden by configure().
  GaOptions options() const;

 protected:
  Outcome run(const Problem& problem, const RunContext& ctx) const override;
  void check(const Params& params) const override;

 private:
  GaOptions options_;
};

void register_ga(Registry& registry);

}  // namespace armplan
