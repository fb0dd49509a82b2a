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

// Each file's subcommands, added to `app` in the order of its help.
void add_solve_commands(CLI::App& app, std::vector<Command>& out);  // solve, verify, list, pareto, plot
void add_paper_command(CLI::App& app, std::vector<Command>& out);   // paper
void add_bench_commands(CLI::App& app, std::vector<Command>& out);  // bench, bench-worker, references, report, export, suite

// --scenario and --seed, as solve and pareto take them.
template <typename Args>
void add_problem_options(CLI::App* sub, Args& a, const std::string& scenario_doc) {
  sub->add_option("--scenario", a.scenario, scenario_doc)->capture_default_str();
  add_integer(sub, "--seed", a.seed, 0, kMaxSeed, "random seed");
}

}  // namespace armplan::cli
