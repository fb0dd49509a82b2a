// The armplan command's parts: each subcommand is added to the command
// line by a function of its own (its options bound to its arguments) and
// returns what runs it; main.cpp parses and runs the one given.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "util/numbers.hpp"

namespace armplan {
struct PlotReport;
}

namespace armplan::cli {

// An integer option read by armplan's one strict parser (src/util/numbers.hpp),
// within [lo, hi]: no wrap-around, no fractions, no trailing text.
template <typename Int>
CLI::Option* add_integer(CLI::App* app, const std::string& name, Int& target, long long lo,
                         long long hi, const std::string& doc) {
  return app->add_option_function<std::string>(
      name,
      [&target, name, lo, hi](const std::string& v) {
        const auto n = parse_integer(v);
        if (!n || *n < lo || *n > hi)
          throw CLI::ValidationError(name, "'" + v + "': expected a whole number in [" +
                                               std::to_string(lo) + ", " + std::to_string(hi) + "]");
        target = static_cast<Int>(*n);
      },
      doc + " (default " + std::to_string(target) + ")");
}

constexpr long long kMaxSeed = 4294967295LL;  // pagmo's seeds are 32-bit
constexpr long long kMaxBudget = 1'000'000'000'000LL;

// --param KEY=VALUE..., each key once.
std::map<std::string, std::string> parse_params(const std::vector<std::string>& kv);
// A comma-separated list, no empty item (InputError naming `field`).
std::vector<std::string> split(const std::string& s, const std::string& field);
// An error of the command line or the input: printed once, by rank 0 when
// started under mpirun (every rank parses the same command line).
void report_error(const std::string& what);
// What `plot` and `solve --plot` drew, and what they could not.
void print_plot_report(const PlotReport& rep, const std::string& dir);

// A subcommand: its CLI11 app (set when it was given) and what runs it.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
  bool under_mpi = false;  // runs under mpirun (bench, references, bench-worker)
};

// solve_commands.cpp
Command add_solve(CLI::App& app);
Command add_verify(CLI::App& app);
Command add_list(CLI::App& app);
Command add_pareto(CLI::App& app);
Command add_plot(CLI::App& app);
// paper.cpp
Command add_paper(CLI::App& app);
// bench_commands.cpp
Command add_bench(CLI::App& app);
Command add_bench_worker(CLI::App& app);
Command add_references(CLI::App& app);
Command add_report(CLI::App& app);
Command add_export(CLI::App& app);
Command add_suite(CLI::App& app);

}  // namespace armplan::cli
