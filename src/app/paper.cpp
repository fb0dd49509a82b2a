// armplan paper: the paper's case study beside its Table 1.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "app/cli.hpp"
#include "app/html_report.hpp"
#include "app/pareto.hpp"
#include "app/plot.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/bench/ioh.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/optimizers/chain.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/solution/solution.hpp"
#include "armplan/solvers/solvers.hpp"
#include "armplan/suite/suite.hpp"
#include "optimizers/parallel.hpp"
#include "util/numbers.hpp"

namespace armplan::cli {
namespace {

struct PaperArgs {
  int seeds = 5;
  int threads = 0;
  std::string solvers = "ga,ga>ipopt,hybrid";
  std::string out;
  int polish_top = 1;
};


// The paper's case study: a fixed bench (both built-in scenarios, each
// solver's default budget, seeds 1..N; runs.jsonl and the summaries in
// --out/bench, resumed when already there) and Table 1 beside its runs; the
// best run of each solver re-run from its seed for its files and figures.
int cmd_paper(const PaperArgs& a) {
  bench::Config c;
  c.scenarios = {"paper-free", "paper-obstacle"};
  c.solvers = split(a.solvers, "--solvers");
  c.seeds = a.seeds;
  c.budget = 0;  // each solver's own default: the paper's 16,200 for the GA
  c.jobs = a.threads;
  c.polish_top = a.polish_top;
  c.resume = true;  // runs are reproducible: a second call reuses the first's
  for (const std::string& spec : c.solvers) make_solver(default_registry(), spec);  // errors first
  std::unique_ptr<OutputDir> out;
  if (!a.out.empty()) out = std::make_unique<OutputDir>(a.out);
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() / ("armplan-paper-" + std::to_string(::getpid()));
  c.out = out ? (out->path() / "bench").string() : scratch.string();
  struct Cleanup {
    std::filesystem::path p;
    bool on;
    ~Cleanup() {
      std::error_code ec;
      if (on) std::filesystem::remove_all(p, ec);
    }
  } cleanup{scratch, !out};
  bench::run(c, std::cerr);
  const std::vector<bench::RunRecord> runs =
      bench::select(c, bench::read_runs(c.out + "/runs.jsonl"));

  std::ostringstream table;
  table << "| scenario | source | runs feasible | fitness f | t_T (s) | f_q (rad) | f_c (m) | f_ot | time/run (s) |\n"
        << "|---|---|---|---|---|---|---|---|---|\n";
  table << std::fixed << std::setprecision(2);
  struct Best {
    std::string scenario, solver;
    std::uint64_t seed;
  };
  std::vector<Best> best;
  for (const std::string& scen : c.scenarios) {
    const PaperResult p = *paper_table1(scen);
    table << "| " << scen << " | paper, Table 1 | 1 run | " << p.fitness << " | " << p.t_T
          << " | " << p.f_q << " | " << p.f_c << " | 0 | |\n";
    for (const std::string& solver : c.solvers) {
      std::vector<bench::RunRecord> rr = bench::of(runs, scen, solver);
      std::sort(rr.begin(), rr.end(), [](const auto& x, const auto& y) { return x.fitness < y.fitness; });
      int feasible = 0;
      std::vector<double> times;
      for (const bench::RunRecord& r : rr) {
        feasible += r.feasible;
        times.push_back(r.wall_time_s);
      }
      auto row = [&](const char* label, const bench::RunRecord& r) {
        table << "| " << scen << " | armplan " << solver << ", " << label << " | " << feasible
              << "/" << rr.size() << " | " << r.fitness << " | " << r.t_T << " | " << r.f_q
              << " | " << r.f_c << " | " << r.f_ot << " | " << std::setprecision(3)
              << bench::median(times) << std::setprecision(2) << " |\n";
      };
      row("best", rr.front());
      row("median", rr[(rr.size() - 1) / 2]);
      row("worst", rr.back());
      best.push_back({scen, solver, rr.front().seed});
    }
  }
  std::cout << "Paper case study, " << a.seeds << " seeds per solver (median row: the middle run by fitness)\n\n"
            << table.str();
  if (!out) return 0;
  out->stage("paper-table.md", table.str());
  struct Files {
    std::string tag, title;
    std::string scenario;
    std::vector<double> x;
  };
  std::vector<Files> files;
  for (const Best& b : best) {
    const TrajectoryProblem problem(*builtin_scenario(b.scenario));
    RunOptions o;
    o.seed = b.seed;
    o.threads = a.threads > 0 ? a.threads : hardware_threads();  // the same result on any count
    o.polish_top = a.polish_top;
    const Result r = make_solver(default_registry(), b.solver)->minimize(problem, o);
    std::string tag = b.scenario + "_" + b.solver;
    std::replace(tag.begin(), tag.end(), '/', '-');
    std::replace(tag.begin(), tag.end(), '>', '+');
    std::replace(tag.begin(), tag.end(), ':', '-');
    out->stage(tag + "_best.json", solution_json(problem, b.scenario, b.solver, b.seed, r).dump(2) + "\n");
    out->stage(tag + "_best.csv", trajectory_csv(problem, r.x));
    files.push_back({tag,
                     b.scenario + ", " + b.solver + ", seed " + std::to_string(b.seed) +
                         " (best of " + std::to_string(a.seeds) + ")",
                     b.scenario, r.x});
  }
  out->commit();
  std::cout << "\nwrote " << out->path().string() << "/paper-table.md, the best runs and the bench in "
            << c.out << "\n";
  for (const Files& f : files) {
    const std::string dir = (out->path() / "figures" / f.tag).string();
    const TrajectoryProblem problem(*builtin_scenario(f.scenario));
    print_plot_report(plot_solution(problem, f.x, f.title, dir), dir);
  }
  return 0;
}

Command add_paper(CLI::App& app) {
  auto pa = std::make_shared<PaperArgs>();
  auto* paper = app.add_subcommand("paper", "the paper's case study beside its Table 1");
  add_integer(paper, "--seeds", pa->seeds, 1, 1'000'000, "seeds per solver");
  paper->add_option("--solvers", pa->solvers, "comma-separated solvers or chains")->capture_default_str();
  paper->add_option("--threads", pa->threads, "threads (default: all cores)")->check(CLI::PositiveNumber);
  paper->add_option("--out", pa->out, "folder for the table and the best runs");
  paper->add_option("--polish-top", pa->polish_top, "see solve --polish-top")->check(CLI::PositiveNumber);
  return {paper, [pa] { return cmd_paper(*pa); }};
}

}  // namespace

void add_paper_command(CLI::App& app, std::vector<Command>& out) { out.push_back(add_paper(app)); }

}  // namespace armplan::cli
