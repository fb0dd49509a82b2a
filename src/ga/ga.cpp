#include "armplan/ga/ga.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "util/rng.hpp"
#include "optimizers/smooth_tools.hpp"

namespace armplan {
namespace {

struct Member {
  std::vector<double> x;
  double f;
};

double sanitize(double f) { return std::isnan(f) ? std::numeric_limits<double>::infinity() : f; }

}  // namespace

bool GaOptions::is_valid(std::string* error) const {
  auto bad = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (population < 2) return bad("ga population must be >= 2, got " + std::to_string(population));
  if (generations < 0) return bad("ga generations must be >= 0, got " + std::to_string(generations));
  if (offspring < 0) return bad("ga offspring must be >= 0, got " + std::to_string(offspring));
  if (tournament < 1) return bad("ga tournament must be >= 1, got " + std::to_string(tournament));
  if (!(crossover_probability >= 0 && crossover_probability <= 1))
    return bad("ga pc must be in [0, 1], got " + std::to_string(crossover_probability));
  if (!(mutation_probability >= 0 && mutation_probability <= 1))
    return bad("ga pm must be in [0, 1], got " + std::to_string(mutation_probability));
  return true;
}

std::vector<ParamSpec> GeneticAlgorithm::parameters() const {
  const GaOptions& d = options_;
  return {
      ParamSpec::integer("population", d.population, 2, 1'000'000, "population size"),
      ParamSpec::integer("generations", d.generations, 0, 100'000'000,
                         "generations (a budget overrides it)"),
      ParamSpec::integer("offspring", d.offspring, 0, 1'000'000,
                         "children per generation (0: the population size)"),
      ParamSpec::integer("tournament", d.tournament, 1, 1'000'000, "tournament size k"),
      ParamSpec::real("pc", d.crossover_probability, 0, 1, "crossover probability per pair"),
      ParamSpec::real("pm", d.mutation_probability, 0, 1, "mutation probability per gene"),
      ParamSpec::text("kernel", d.simd ? "simd" : "exact", {"exact", "simd"},
                      "fitness kernel: exact (bit for bit) or simd (AVX2/AVX-512 lanes, "
                      "equal to ~1e-15)"),
  };
}

namespace {
GaOptions options_from(const Params& p) {
  GaOptions g;
  g.population = static_cast<int>(p.integer("population"));
  g.generations = static_cast<int>(p.integer("generations"));
  g.offspring = static_cast<int>(p.integer("offspring"));
  g.tournament = static_cast<int>(p.integer("tournament"));
  g.crossover_probability = p.real("pc");
  g.mutation_probability = p.real("pm");
  g.simd = p.text("kernel") == "simd";
  return g;
}
}  // namespace

GaOptions GeneticAlgorithm::options() const { return options_from(params()); }

void GeneticAlgorithm::check(const Params& params) const {
  std::string error;
  if (!options_from(params).is_valid(&error)) throw InputError(error);
}

Outcome GeneticAlgorithm::run(const Problem& problem, const RunContext& ctx) const {
  const GaOptions g = options();
  std::string error;
  if (!g.is_valid(&error)) throw InputError(error);
  const long budget = ctx.budget;
  const int dim = problem.dimension();
  const auto& lo = problem.lower();
  const auto& hi = problem.upper();
  const int pop = static_cast<int>(std::min<long>(g.population, budget));
  const int lambda = g.offspring_per_generation();
  Rng rng(ctx.seed);

  // Initial population.
  std::vector<std::vector<double>> xs(pop, std::vector<double>(dim));
  for (auto& x : xs)
    for (int i = 0; i < dim; ++i) x[i] = rng.uniform(lo[i], hi[i]);
  if (ctx.x0) xs[0] = *ctx.x0;
  const auto kernel = g.simd ? Problem::BatchKernel::simd : Problem::BatchKernel::exact;
  std::vector<double> fs = problem.fitness_batch(xs, ctx.threads, kernel);
  // Distinct good chromosomes seen over the whole run (for --polish-top).
  Archive archive(problem);
  std::vector<Member> population(pop);
  for (int k = 0; k < pop; ++k) {
    archive.insert(xs[k], fs[k]);
    population[k] = {std::move(xs[k]), sanitize(fs[k])};
  }
  long used = pop;
  int generations = 0;

  auto by_fitness = [](const Member& a, const Member& b) { return a.f < b.f; };
  std::stable_sort(population.begin(), population.end(), by_fitness);

  auto tournament = [&]() -> const Member& {
    int best = static_cast<int>(rng.below(pop));
    for (int k = 1; k < g.tournament; ++k) {
      const int c = static_cast<int>(rng.below(pop));
      if (population[c].f < population[best].f) best = c;
    }
    return population[best];
  };

  while (used < budget) {
    const int count = static_cast<int>(std::min<long>(lambda, budget - used));
    std::vector<std::vector<double>> children;
    children.reserve(count + 1);
    while (static_cast<int>(children.size()) < count) {
      std::vector<double> a = tournament().x;
      std::vector<double> b = tournament().x;
      if (dim > 1 && rng.uniform() < g.crossover_probability) {
        const int cut = 1 + static_cast<int>(rng.below(dim - 1));  // between genes
        for (int i = cut; i < dim; ++i) std::swap(a[i], b[i]);
      }
      for (auto* c : {&a, &b})
        for (int i = 0; i < dim; ++i)
          if (rng.uniform() < g.mutation_probability) (*c)[i] = rng.uniform(lo[i], hi[i]);
      children.push_back(std::move(a));
      if (static_cast<int>(children.size()) < count) children.push_back(std::move(b));
    }
    const std::vector<double> cf = problem.fitness_batch(children, ctx.threads, kernel);
    used += count;
    for (int k = 0; k < count; ++k) {
      archive.insert(children[k], cf[k]);
      population.push_back({std::move(children[k]), sanitize(cf[k])});
    }
    // Children replace the worst members: keep the best `pop` of the union.
    std::stable_sort(population.begin(), population.end(), by_fitness);
    population.resize(pop);
    ++generations;
  }

  Outcome out;
  out.x = population.front().x;
  out.candidates = archive.best_first();
  out.status = Status::budget_exhausted;
  out.message = std::to_string(generations) + " generations, " + std::to_string(used) +
                " evaluations";
  return out;
}

void register_ga(Registry& registry) {
  registry.add("ga",
               "the paper's GA: population 200, 80 generations of 200 offspring, "
               "5-tournament, 1-point crossover Pc=0.8, reset mutation Pm=0.05, elitist",
               {"ga"}, [](const std::string&) { return std::make_unique<GeneticAlgorithm>(); });
}

}  // namespace armplan
