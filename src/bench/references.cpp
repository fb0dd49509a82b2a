#include "armplan/bench/references.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "bench/json.hpp"
#include "bench/writers.hpp"
#include "util/files.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

namespace armplan::bench {

References load_references(const std::string& path, bool may_be_missing) {
  const std::optional<std::string> text = read_optional_input(path, "references", kMaxSideFileBytes);
  if (!text) {
    if (!may_be_missing)
      throw InputError("references '" + path + "': no such file (--update-references makes one)");
    return {};
  }
  return parse_references(*text, path);
}

References parse_references(const std::string& content, const std::string& path) {
  References refs;
  nlohmann::json j;
  try {
    j = strict::parse_unique(content);
  } catch (const std::exception& e) {
    throw InputError("references '" + path + "': not valid JSON (" + e.what() + ")");
  }
  if (!j.contains("references") || !j["references"].is_object())
    throw InputError("references '" + path + "': field 'references' (an object) is missing");
  for (const auto& [id, e] : j["references"].items()) {
    const std::string where = "references '" + path + "': " + quote_value(id);
    Reference r;
    try {
      using namespace strict;
      r.fitness = finite(member(e, "fitness"), "fitness");
      r.x = finites(member(e, "x"), "x");
      r.solver = text(member(e, "solver"), "solver");
      r.seed = seed(member(e, "seed"), "seed");
      r.budget = whole(member(e, "budget"), "budget");
    } catch (const std::exception& ex) {
      throw InputError(where + ": " + ex.what());
    }
    const TrajectoryProblem problem(resolve_scenario(id));
    if (static_cast<int>(r.x.size()) != problem.dimension())
      throw InputError(where + ": x has " + std::to_string(r.x.size()) + " genes, the instance " +
                       std::to_string(problem.dimension()));
    const std::vector<std::string> outside = bounds_violations(problem, r.x);
    if (!outside.empty()) throw InputError(where + ": x: " + outside.front());
    const double f = problem.criteria(r.x.data()).fitness;
    if (!(std::abs(f - r.fitness) <= 1e-9 * std::max(1.0, std::abs(f))))
      throw InputError(where + ": stored fitness " + fmt(r.fitness, 10) + ", re-evaluated " +
                       fmt(f, 10));
    if (!problem.verify(r.x.data()).feasible)
      throw InputError(where + ": the point fails verification (continuous time)");
    refs[id] = r;
  }
  return refs;
}

void save_references(const std::string& path, const References& refs) {
  nlohmann::ordered_json j;
  j["about"] =
      "Best-known verified paper fitness per instance (f_ref of the bench targets), with the "
      "point and how it was found; re-checked on load. Made by armplan references, improved by "
      "armplan bench --update-references.";
  nlohmann::ordered_json all = nlohmann::ordered_json::object();
  for (const auto& [id, r] : refs)
    all[id] = {{"fitness", r.fitness}, {"solver", r.solver}, {"seed", r.seed},
               {"budget", r.budget}, {"x", r.x}};
  j["references"] = all;
  write_atomic(path, j.dump(1) + "\n");
}

int improve_references(References& refs, const std::vector<RunRecord>& runs) {
  std::map<std::string, const RunRecord*> best;  // the best verified run per scenario
  for (const RunRecord& r : runs) {
    if (!r.feasible || !std::isfinite(r.fitness)) continue;
    const RunRecord*& b = best[r.scenario];
    if (!b || r.fitness < b->fitness) b = &r;
  }
  int changed = 0;
  for (const auto& [id, r] : best) {
    const auto it = refs.find(id);
    if (it != refs.end() && !(r->fitness < it->second.fitness)) continue;
    refs[id] = {r->fitness, r->x, r->solver, r->seed, r->budget};
    ++changed;
  }
  return changed;
}

}  // namespace armplan::bench
