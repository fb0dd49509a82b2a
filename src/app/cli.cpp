// The helpers every subcommand of the armplan command shares.
#include "app/cli.hpp"

#include <iostream>
#include <optional>
#include <sstream>

#include "app/plot.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/runner/runner.hpp"

namespace armplan::cli {

std::map<std::string, std::string> parse_params(const std::vector<std::string>& kv) {
  std::map<std::string, std::string> out;
  for (const std::string& s : kv) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--param '" + s + "': expected KEY=VALUE");
    if (!out.emplace(s.substr(0, eq), s.substr(eq + 1)).second)
      throw InputError("--param '" + s + "': '" + s.substr(0, eq) + "' is given twice");
  }
  return out;
}

std::vector<std::string> split(const std::string& s, const std::string& field) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) throw InputError(field + " '" + s + "': empty item in the list");
    out.push_back(item);
  }
  return out;
}

void report_error(const std::string& what) {
  if (const std::optional<int> rank = bench::launcher_rank(); rank && *rank != 0) return;
  std::cerr << "armplan: error: " << what << "\n";
}

void print_plot_report(const PlotReport& rep, const std::string& dir) {
  if (rep.gnuplot) {
    std::cout << "figures   ";
    if (rep.figures.size() <= 24) {
      for (size_t k = 0; k < rep.figures.size(); ++k) std::cout << (k ? ", " : "") << rep.figures[k];
    } else {  // a suite's: the count, not a thousand names
      std::cout << rep.figures.size() << " figure files (SVG and PNG; beside them their .dat and .gp)";
    }
    std::cout << " in " << dir << "\n";
  } else {
    std::cout << "figures   gnuplot not found: wrote the data and the .gp scripts to " << dir
              << " (install gnuplot-nox, then run gnuplot on each script there)\n";
  }
}

}  // namespace armplan::cli
