#include "ga/ga.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "optimizers/parallel.hpp"
#include "optimizers/rng.hpp"
#include "optimizers/smooth_tools.hpp"
#include "problem/scenario.hpp"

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

GaOptions ga_options_from(const RunOptions& o) {
  GaOptions g;
  g.population = static_cast<int>(param_integer(o, "population", g.population));
  g.generations = static_cast<int>(param_integer(o, "generations", g.generations));
  g.offspring = static_cast<int>(param_integer(o, "offspring", g.offspring));
  g.tournament = static_cast<int>(param_integer(o, "tournament", g.tournament));
  g.crossover_probability = param_number(o, "pc", g.crossover_probability);
  g.mutation_probability = param_number(o, "pm", g.mutation_probability);
  return g;
}

Result GeneticAlgorithm::minimize(const Problem& problem, const RunOptions& o) const {
  const auto t0 = std::chrono::steady_clock::now();
  const EvalCounts before = problem.counts();
  GaOptions g = options_;
  if (!o.params.empty()) g = ga_options_from(o);
  std::string error;
  if (!g.is_valid(&error)) throw InputError(error);
  const long budget = o.budget > 0 ? o.budget : g.evaluations();
  const int dim = problem.dimension();
  const auto& lo = problem.lower();
  const auto& hi = problem.upper();
  const int pop = static_cast<int>(std::min<long>(g.population, budget));
  const int lambda = g.offspring_per_generation();
  Rng rng(o.seed);

  Result r;
  r.solver = name();
  r.budget = budget;

  // Initial population.
  std::vector<std::vector<double>> xs(pop, std::vector<double>(dim));
  for (auto& x : xs)
    for (int i = 0; i < dim; ++i) x[i] = rng.uniform(lo[i], hi[i]);
  if (o.x0) {
    xs[0] = *o.x0;
    for (int i = 0; i < dim; ++i) xs[0][i] = std::clamp(xs[0][i], lo[i], hi[i]);
  }
  std::vector<double> fs = evaluate_fitness_batch(problem, xs, o.threads);
  // Distinct good chromosomes seen over the whole run (for --polish-top).
  Archive archive(problem);
  std::vector<Member> population(pop);
  for (int k = 0; k < pop; ++k) {
    archive.insert(xs[k], fs[k]);
    population[k] = {std::move(xs[k]), sanitize(fs[k])};
  }
  long used = pop;

  auto by_fitness = [](const Member& a, const Member& b) { return a.f < b.f; };
  std::stable_sort(population.begin(), population.end(), by_fitness);
  auto record = [&]() {
    HistoryPoint h;
    h.evaluations = used;
    h.best = population.front().f;
    double sum = 0;
    int finite = 0;
    for (const Member& m : population)
      if (std::isfinite(m.f)) {
        sum += m.f;
        ++finite;
      }
    h.mean = finite > 0 ? sum / finite : std::numeric_limits<double>::infinity();
    r.history.push_back(h);
  };
  record();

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
    const std::vector<double> cf = evaluate_fitness_batch(problem, children, o.threads);
    used += count;
    for (int k = 0; k < count; ++k) {
      archive.insert(children[k], cf[k]);
      population.push_back({std::move(children[k]), sanitize(cf[k])});
    }
    // Children replace the worst members: keep the best `pop` of the union.
    std::stable_sort(population.begin(), population.end(), by_fitness);
    population.resize(pop);
    record();
  }

  r.x = population.front().x;
  r.f = population.front().f;
  r.candidates = archive.best_first();
  r.status = std::isfinite(r.f) ? Status::budget_exhausted : Status::infeasible;
  r.message = std::to_string(r.history.size() - 1) + " generations, " + std::to_string(used) +
              " evaluations";
  r.evaluations = problem.counts() - before;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void register_ga(Registry& registry) {
  registry.add("ga",
               "the paper's GA: population 200, 80 generations of 200 offspring, "
               "5-tournament, 1-point crossover Pc=0.8, reset mutation Pm=0.05, elitist",
               {"ga"}, [](const std::string&) { return std::make_unique<GeneticAlgorithm>(); });
}

}  // namespace armplan
