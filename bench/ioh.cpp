#include "bench/ioh.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "bench/writers.hpp"
#include "problem/io/scenario_yaml.hpp"
#include "problem/numbers.hpp"

namespace armplan::bench {
namespace fs = std::filesystem;

namespace {

// The IOHprofiler "function": the scenario's family, as a file-name tag.
std::string ioh_family(const std::string& scenario) { return file_tag(family_of(scenario)); }

std::string value(double v) {
  if (std::isinf(v)) return v > 0 ? "Inf" : "-Inf";
  return exact_text(v);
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
  std::vector<std::string> files;
  for (const std::string& solver : c.solvers) {
    const fs::path dir = fs::path(out) / file_tag(solver);
    // family -> dimension -> (.info entries, .dat blocks)
    std::map<std::string, std::map<int, std::pair<std::string, std::string>>> content;
    for (const std::string& scenario : c.scenarios)
      for (const RunRecord& r : of(runs, scenario, solver)) {
        const std::string family = ioh_family(scenario);
        auto& [info, dat] = content[family][dimension.at(scenario)];
        double last = INFINITY;
        std::ostringstream block;
        block << "\"function evaluation\" \"best-so-far f(x)\"\n";
        for (const HistoryPoint& h : r.history) {
          block << h.evaluations << " " << value(h.best) << "\n";
          last = h.best;
        }
        if (r.history.empty() || r.history.back().evaluations < r.evaluations)
          block << r.evaluations << " " << value(last) << "\n";
        dat += block.str();
        info += (info.empty() ? "" : ", ") + std::to_string(instance.at(scenario)) + ":" +
                std::to_string(r.evaluations) + "|" + value(last);
      }
    for (const auto& [family, dims] : content) {
      std::ostringstream info;
      for (const auto& [d, entry] : dims) {
        const std::string dat = "data_f" + family + "/IOHprofiler_f" + family + "_DIM" +
                                std::to_string(d) + ".dat";
        info << "suite = 'armplan', funcId = '" << family << "', DIM = " << d << ", algId = '"
             << solver << "'\n"
             << "% armplan bench: best-so-far paper fitness (minimised) at the exact call of "
                "each improvement; evaluations = problem calls\n"
             << dat << ", " << entry.first << "\n";
        fs::create_directories(dir / ("data_f" + family));
        write_atomic(dir / dat, entry.second);
        files.push_back((fs::path(file_tag(solver)) / dat).string());
      }
      const std::string name = "IOHprofiler_f" + family + ".info";
      write_atomic(dir / name, info.str());
      files.push_back((fs::path(file_tag(solver)) / name).string());
    }
  }
  return files;
}

}  // namespace armplan::bench
