#include "armplan/bench/ioh.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "bench/folder.hpp"
#include "bench/writers.hpp"
#include "util/outputs.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "util/numbers.hpp"

namespace armplan::bench {
namespace fs = std::filesystem;

namespace {

// The IOHprofiler "function": the scenario's family (its files named by its
// file_tag).
std::string ioh_family(const std::string& scenario) { return family_of(scenario); }

std::string value(double v) {
  if (std::isinf(v)) return v > 0 ? "Inf" : "-Inf";
  return exact_text(v);
}

// A quoted header value: the reader splits the line at commas and takes
// quotes off, so neither may stand inside one.
std::string quoted(std::string v) {
  for (char& ch : v)
    if (ch == '\'' || ch == '"' || ch == ',' || ch == '\n' || ch == '\r') ch = '_';
  return "'" + v + "'";
}

}  // namespace

std::vector<std::string> write_ioh(const Config& c, const std::vector<RunRecord>& all,
                                   const std::string& out) {
  const std::vector<RunRecord> runs = select(c, all);
  // Instance numbers: per (family, dimension), in the configuration's order.
  std::map<std::string, int> dimension;
  std::map<std::string, int> instance;
  std::map<std::pair<std::string, int>, int> count;
  for (const std::string& s : c.scenarios) {
    const int d = layout_of(resolve_scenario(s)).dimension();
    dimension[s] = d;
    instance[s] = ++count[{ioh_family(s), d}];
  }
  // Function ids: 1, 2, ... by family, in the configuration's order.
  std::map<std::string, int> func_id;
  for (const std::string& s : c.scenarios)
    func_id.emplace(ioh_family(s), static_cast<int>(func_id.size()) + 1);
  ProtectedPaths inputs({}, "the bench folder");
  if (!c.out.empty())
    for (const std::string& f : folder_files()) inputs.add(fs::path(c.out) / f);
  StagedOutputs staged(out, "--out", "armplan export", inputs);
  for (const std::string& solver : c.solvers) {
    const fs::path dir = file_tag(solver);
    // family -> dimension -> (.info entries, .dat blocks)
    std::map<std::string, std::map<int, std::pair<std::string, std::string>>> content;
    for (const std::string& scenario : c.scenarios)
      for (const RunRecord& r : of(runs, scenario, solver)) {
        const std::string family = ioh_family(scenario);
        auto& [info, dat] = content[family][dimension.at(scenario)];
        // The verified best-so-far (the history); a run whose answer fails
        // verification (continuous time) counts as reaching nothing, as in every
        // table: its block is its last evaluation at Inf.
        double last = INFINITY;
        std::ostringstream block;
        block << "\"function evaluation\" \"best-so-far f(x)\"\n";
        if (r.feasible)
          for (const HistoryPoint& h : r.history) {
            block << h.evaluations << " " << value(h.best) << "\n";
            last = h.best;
          }
        if (!r.feasible || r.history.empty() || r.history.back().evaluations < r.evaluations)
          block << r.evaluations << " " << value(last) << "\n";
        dat += block.str();
        info += (info.empty() ? "" : ", ") + std::to_string(instance.at(scenario)) + ":" +
                std::to_string(r.evaluations) + "|" + value(last);
      }
    for (const auto& [family, dims] : content) {
      const std::string id = std::to_string(func_id.at(family));
      const std::string folder = "data_f" + id + "_" + file_tag(family);
      std::ostringstream info;
      for (const auto& [d, entry] : dims) {
        const std::string dat = folder + "/IOHprofiler_f" + id + "_DIM" + std::to_string(d) + ".dat";
        info << "suite = 'armplan', funcId = " << id << ", funcName = " << quoted(family)
             << ", DIM = " << d << ", maximization = F, algId = " << quoted(solver)
             << ", algInfo = 'armplan bench'\n"
             << "% best-so-far paper fitness (minimised) over the points that pass "
                "verification (continuous time), at the exact call of each improvement; evaluations = problem "
                "calls\n"
             << dat << ", " << entry.first << "\n";
        staged.write((dir / dat).string(), entry.second);
      }
      const std::string name = "IOHprofiler_f" + id + "_" + file_tag(family) + ".info";
      staged.write((dir / name).string(), info.str());
    }
  }
  return staged.commit();
}

}  // namespace armplan::bench
