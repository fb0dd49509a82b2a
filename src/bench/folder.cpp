// Reading a bench folder for post-processing: config.json with the cost
// weights and references it was made with, and the re-check of its records.
#include "bench/folder.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "armplan/bench/references.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"
#include "util/files.hpp"
#include "util/numbers.hpp"

namespace armplan::bench {
namespace fs = std::filesystem;

std::vector<std::string> folder_files() {
  return {"config.json",  "runs.jsonl",  "events.jsonl",     "references.json",
          "cost_weights.json", ".armplan.lock", "summary.md", "summary.csv",
          "summary.json", "runs.csv", "ecdf.csv", "convergence.csv",
          "ecdf_aggregated.csv", "scaling.csv"};
}

std::map<std::string, CostWeights> load_cost_weights(const fs::path& path) {
  const std::optional<std::string> text = read_optional_input(path, "cost weights", kMaxSideFileBytes);
  if (!text) return {};
  return parse_cost_weights(*text, path.string());
}

std::map<std::string, CostWeights> parse_cost_weights(const std::string& text,
                                                      const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw InputError(path + ": expected an object of scenarios");
  std::map<std::string, CostWeights> out;
  for (const auto& [s, e] : j.items()) {
    double w[2];
    const char* keys[2] = {"smooth_value", "smooth_derivatives"};
    for (int k = 0; k < 2; ++k) {
      if (!e.is_object() || !e.contains(keys[k]) || !e[keys[k]].is_number() ||
          !(e[keys[k]].get<double>() > 0) || !std::isfinite(e[keys[k]].get<double>()))
        throw InputError(path + ": " + quote_value(s) + "." + keys[k] + ": expected a positive number");
      w[k] = e[keys[k]].get<double>();
    }
    out[s] = {w[0], w[1]};
  }
  return out;
}

Config read_bench(const std::string& dir) {
  Config c = read_config(dir);
  for (const auto& [s, w] : load_cost_weights(fs::path(dir) / "cost_weights.json"))
    if (std::find(c.scenarios.begin(), c.scenarios.end(), s) != c.scenarios.end()) c.weights[s] = w;
  const fs::path refs = fs::path(dir) / "references.json";
  if (fs::exists(refs)) {
    c.references = refs.string();
    for (const auto& [id, r] : load_references(refs.string())) c.reference_values[id] = r.fitness;
  }
  return c;
}

BenchFolder open_bench(const std::string& dir) {
  for (const char* f : {"config.json", "runs.jsonl"})
    if (!fs::exists(fs::path(dir) / f))
      throw InputError("'" + dir + "' is not a bench folder: " + f + " is missing");
  BenchFolder b;
  b.config = read_bench(dir);
  const std::string runs = (fs::path(dir) / "runs.jsonl").string();
  b.runs = select(b.config, read_runs(runs));
  recheck_runs(b.runs, runs);
  return b;
}

void recheck_runs(const std::vector<RunRecord>& runs, const std::string& path,
                  const std::map<std::string, Scenario>* scenarios) {
  std::map<std::string, std::unique_ptr<TrajectoryProblem>> problems;
  auto problem_of = [&](const RunRecord& r) -> const TrajectoryProblem& {
    auto& slot = problems[r.scenario];
    if (!slot) {
      if (scenarios && scenarios->count(r.scenario))
        slot = std::make_unique<TrajectoryProblem>(scenarios->at(r.scenario));
      else
        slot = std::make_unique<TrajectoryProblem>(resolve_scenario(r.scenario));
    }
    return *slot;
  };
  auto bad = [&](const RunRecord& r, const std::string& what) {
    return InputError(path + ": line " + std::to_string(r.line) + " (" + r.scenario + ", " +
                      r.solver + ", seed " + std::to_string(r.seed) + "): " + what);
  };
  std::map<std::pair<std::string, std::string>, const RunRecord*> best;
  for (const RunRecord& r : runs) {
    if (is_lost(r)) continue;
    const TrajectoryProblem* q = nullptr;
    try {
      q = &problem_of(r);
    } catch (const InputError& e) {
      throw bad(r, e.what());
    }
    const TrajectoryProblem& p = *q;
    if (!r.definition.empty() && r.definition != definition_fingerprint(p.scenario()))
      throw bad(r, "made on another definition of the scenario (fingerprint " + r.definition +
                       ", now " + definition_fingerprint(p.scenario()) + ")");
    if (static_cast<int>(r.x.size()) != p.dimension())
      throw bad(r, "x has " + std::to_string(r.x.size()) + " genes, the scenario " +
                       std::to_string(p.dimension()));
    const std::vector<std::string> outside = bounds_violations(p, r.x);
    if (!outside.empty()) throw bad(r, "x: " + outside.front());
    const double f = p.criteria(r.x.data()).fitness;
    const bool same = std::isfinite(f) ? std::abs(f - r.fitness) <= 1e-9 * std::max(1.0, std::abs(f))
                                       : !std::isfinite(r.fitness);
    if (!same)
      throw bad(r, "stored fitness " + exact_text(r.fitness) + ", re-evaluated from x " +
                       exact_text(f));
    if (!r.feasible) continue;
    const RunRecord*& b = best[{r.scenario, r.solver}];
    if (!b || r.fitness < b->fitness) b = &r;
  }
  for (const auto& [key, r] : best)
    if (!problem_of(*r).verify(r->x.data()).feasible)
      throw bad(*r, "recorded as verified, but fails verification (continuous time)");
}

}  // namespace armplan::bench
