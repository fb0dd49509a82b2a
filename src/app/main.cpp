// The armplan command: solve, verify, paper, list.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "armplan/solvers/solvers.hpp"
#include "app/pareto.hpp"
#include "app/plot.hpp"
#include "app/html_report.hpp"
#include "armplan/solution/solution.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/bench/ioh.hpp"
#include "armplan/optimizers/chain.hpp"
#include "optimizers/parallel.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "util/numbers.hpp"
#include "armplan/suite/suite.hpp"

namespace {

using namespace armplan;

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

struct SolveArgs {
  std::string scenario = "paper-free";
  std::string solver = "ga";
  std::uint64_t seed = 1;
  long budget = 0;
  int threads = 0;
  std::string out;
  std::vector<std::string> params;
  int polish_top = 1;
  bool plot = false;
};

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

int cmd_solve(const SolveArgs& a) {
  const Scenario scenario = resolve_scenario(a.scenario);
  // Unknown solver, bad parameters: errors before any work.
  const auto solver = make_solver(default_registry(), a.solver, parse_params(a.params));
  RunOptions o;
  o.seed = a.seed;
  o.budget = a.budget;
  o.threads = a.threads > 0 ? a.threads : hardware_threads();
  o.polish_top = a.polish_top;
  const TrajectoryProblem problem(scenario);
  solver->check_problem(problem);  // e.g. NLopt refusing the problem: before the folder
  OutputDir out(a.out);
  const Result r = solver->minimize(problem, o);
  const nlohmann::ordered_json sol = solution_json(problem, a.scenario, a.solver, a.seed, r);
  out.stage("solution.json", sol.dump(2) + "\n");
  out.stage("trajectory.csv", trajectory_csv(problem, r.x));
  out.commit();
  const Report rep = evaluate_report(problem, r.x);
  std::cout << "scenario  " << scenario.name << ", solver " << a.solver << ", seed " << a.seed
            << "\n"
            << summary_text(problem, rep, r.x) << "status    " << to_string(r.status) << ", "
            << (!std::isfinite(rep.criteria.fitness) ? "infeasible"
                : rep.verification.feasible          ? "verified"
                                                     : "unverified")
            << ": " << r.message << "\n"
            << "calls     " << r.calls.total() << ": fitness " << r.calls.fitness + r.calls.penalized
            << ", smooth value " << r.calls.smooth_value << ", smooth with derivatives "
            << r.calls.smooth_derivatives << "; wall time " << std::fixed << std::setprecision(3)
            << r.wall_time_s << " s, CPU " << r.cpu_time_s << " s\n"
            << "wrote     " << (out.path() / "solution.json").string() << ", "
            << (out.path() / "trajectory.csv").string() << "\n";
  if (a.plot)
    print_plot_report(plot_solution(problem, r.x, scenario.name + ", " + a.solver + ", seed " +
                                                      std::to_string(a.seed),
                                    out.path().string()),
                      out.path().string());
  // A trajectory that fails verification (continuous time) is not a result to
  // use: the files are written (to inspect), the exit status says so.
  const bool usable = rep.verification.feasible && std::isfinite(rep.criteria.fitness);
  if (!usable) {
    std::cerr << "armplan: the result fails verification (see " << (out.path() / "solution.json").string()
              << ", verification); exit status 4\n";
    return 4;
  }
  return 0;
}

struct PlotArgs {
  std::string path, out;
  int snapshots = 11, frames = 60;
};

int cmd_plot(const PlotArgs& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(a.path, ec)) {
    const std::string out = a.out.empty() ? (fs::path(a.path) / "figures").string() : a.out;
    print_plot_report(plot_bench(a.path, out), out);
    return 0;
  }
  if (!fs::exists(a.path, ec))
    throw InputError("plot: '" + a.path + "' is neither a bench folder nor a readable solution.json");
  const SolutionFile file = load_solution(a.path);
  const TrajectoryProblem problem(file.scenario);
  const std::vector<double>& x = file.x;
  const nlohmann::json& j = file.json;
  const std::string out = a.out.empty() ? fs::path(a.path).parent_path().string() : a.out;
  PlotOptions po;
  po.snapshots = a.snapshots;
  po.frames = a.frames;
  const std::string title = file.scenario.name + ", " + j.value("solver", std::string("?")) + ", seed " +
                            std::to_string(j.value("seed", 0));
  print_plot_report(plot_solution(problem, x, title, out.empty() ? "." : out, po), out.empty() ? "." : out);
  return 0;
}

// Exit status: 0 the file agrees and the trajectory is feasible; 3 it
// agrees and the trajectory fails verification; 5 the file disagrees with a
// fresh evaluation (each difference printed); 6 the embedded scenario
// definition is not its source's (each field printed; the trajectory is
// evaluated on the source's); 2 unreadable or malformed. The source: a
// built-in scenario or suite instance rebuilt from the file's scenario id,
// or `scenario_file` when given; with neither, the embedded definition only
// (said so).
int cmd_verify(const std::string& path, const std::string& scenario_file) {
  const SolutionFile file = load_solution(path);
  std::optional<Scenario> source;
  std::string source_name;
  const std::string id = file.json.value("scenario", std::string());
  std::error_code ec;
  if (!scenario_file.empty()) {
    source = load_scenario_file(scenario_file);
    source_name = scenario_file;
  } else if (builtin_scenario(id) || (is_suite_instance(id) && !std::filesystem::exists(id, ec))) {
    source = resolve_scenario(id);
    source_name = "the " + std::string(builtin_scenario(id) ? "built-in scenario " : "suite instance ") +
                  quote_value(id);
  }
  std::vector<std::string> changed;
  if (source) changed = definition_changes(scenario_to_yaml(file.scenario), scenario_to_yaml(*source));
  const Scenario& scenario = source ? *source : file.scenario;
  const TrajectoryProblem problem(scenario);
  const SolutionCheck check = check_solution(problem, file, path);
  std::cout << "scenario  " << scenario.name << "\n" << summary_text(problem, check.report, file.x);
  if (!source)
    std::cout << "source    none to compare: checked against the definition embedded in the file "
                 "only (--scenario FILE names its source)\n";
  for (const std::string& d : changed) std::cout << "DEFINITION " << d << "\n";
  if (!changed.empty()) {
    std::cerr << "armplan: " << path << "'s embedded scenario definition differs from "
              << source_name << " in " << changed.size()
              << " fields (embedded -> source; evaluated on the source's); exit status 6\n";
    return 6;
  }
  if (source) std::cout << "source    the embedded definition is " << source_name << "'s\n";
  for (const std::string& d : check.differences) std::cout << "DIFFERS   " << d << "\n";
  if (!check.differences.empty()) {
    std::cerr << "armplan: " << path << " disagrees with a fresh evaluation in "
              << check.differences.size() << " fields; exit status 5\n";
    return 5;
  }
  if (check.compared) std::cout << "stored    metrics and verification (matches)\n";
  return check.report.verification.feasible ? 0 : 3;
}

int cmd_list() {
  std::cout << "scenarios:\n";
  for (const std::string& n : builtin_scenarios()) {
    const Scenario s = *builtin_scenario(n);
    std::cout << "  " << std::left << std::setw(22) << n << s.description << "\n";
  }
  std::cout << "  FILE.yaml             a scenario file (see scenarios/)\n";
  std::cout << "solvers (chain with '>', e.g. ga>ipopt; parameters: --param KEY=VALUE, in a "
               "chain --param STAGE.KEY=VALUE):\n";
  for (const auto& l : default_registry().list()) {
    std::cout << "  " << std::left << std::setw(22) << l.name << l.description << "\n";
    const auto solver = default_registry().create(l.name);
    std::istringstream lines(describe(solver->parameters()));
    for (std::string line; std::getline(lines, line);)
      std::cout << "  " << std::setw(22) << "" << "  " << line << "\n";
  }
  return 0;
}

struct PaperArgs {
  int seeds = 5;
  int threads = 0;
  std::string solvers = "ga,ga>ipopt,hybrid";
  std::string out;
  int polish_top = 1;
};

std::vector<std::string> split(const std::string& s, const std::string& field) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) throw InputError(field + " '" + s + "': empty item in the list");
    out.push_back(item);
  }
  return out;
}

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

// An error of the command line or the input: printed once, by rank 0 when
// started under mpirun (every rank parses the same command line).
void report_error(const std::string& what) {
  if (const std::optional<int> rank = bench::launcher_rank(); rank && *rank != 0) return;
  std::cerr << "armplan: error: " << what << "\n";
}

// `armplan bench`: the options are bound into bench::Config directly; what
// is left here are those that need words of their own: --solver-set (a
// preset list of solvers), --problem-suite (a suite of problem instances,
// include/armplan/suite/suite.hpp), --ref.
// This program's own file, for the bench's worker processes.
std::string self_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

struct BenchExtras {
  std::string solver_set, problem_suite;
  bool scenarios_given = false;
  std::vector<std::string> refs;
};

int cmd_bench(bench::Config c, const BenchExtras& a) {
  if (!a.solver_set.empty()) {
    if (a.solver_set != "default")
      throw InputError("--solver-set: unknown set '" + a.solver_set + "' (known: default)");
    const std::vector<std::string> set = bench::default_suite();
    c.solvers.insert(c.solvers.begin(), set.begin(), set.end());
  }
  if (c.solvers.empty()) throw InputError("--solvers or --solver-set: name the solvers to run");
  if (!a.problem_suite.empty()) {
    if (!a.scenarios_given) c.scenarios.clear();
    for (const SuiteEntry& e : suite_entries(a.problem_suite)) c.scenarios.push_back(e.id);
  }
  for (const std::string& item : a.refs) {
    const size_t eq = item.find('=');
    const std::string name = eq == std::string::npos ? "*" : item.substr(0, eq);
    const std::string value = eq == std::string::npos ? item : item.substr(eq + 1);
    const auto v = parse_real(value);
    if (!v) throw InputError("--ref '" + item + "': expected VALUE or SCENARIO=VALUE");
    c.refs[name] = *v;
  }
  c.worker = self_executable();
  const int lost = bench::run(c, std::cerr);
  if (lost == bench::kServedRank) return 0;  // a rank that served rank 0's bench
  std::cout << "wrote " << c.out << "/summary.md, summary.csv, summary.json, runs.csv, runs.jsonl, "
            << "ecdf.csv, convergence.csv\n";
  std::ifstream md(c.out + "/summary.md");
  std::cout << md.rdbuf();
  if (lost > 0) {
    std::cerr << "armplan: error: " << lost
              << " runs were lost to a crash, a timeout or a lost rank (status in runs.jsonl)\n";
    return bench::end_mpi(3);
  }
  return bench::end_mpi(0);
}

// `armplan bench-worker` (hidden): one run of a bench in its own process,
// its record on stdout (src/runner/runner.cpp starts it).
struct WorkerArgs {
  std::string scenario, solver;
  std::uint64_t seed = 1;
  long budget = 0;
  int polish_top = 1;
};

int cmd_bench_worker(const WorkerArgs& a) {
  bench::Config c;
  c.budget = a.budget;
  c.polish_top = a.polish_top;
  std::cout << bench::to_json(bench::execute_job(c, a.scenario, a.solver, a.seed)).dump() << "\n";
  return std::cout.flush() ? 0 : 1;
}

// `armplan export BENCHDIR`: the bench's runs in the IOHprofiler format.
int cmd_export(const std::string& dir, const std::string& out_arg) {
  const bench::BenchFolder b = bench::open_bench(dir);
  const std::string out = out_arg.empty() ? dir + "/ioh" : out_arg;
  const auto files = bench::write_ioh(b.config, b.runs, out);
  std::cout << "wrote " << files.size() << " IOHprofiler files to " << out
            << " (load the folder, or a zip of it, into IOHanalyzer)\n";
  return 0;
}

// `armplan suite list|show`: the problem suite (include/armplan/suite/suite.hpp).
struct SuiteArgs {
  std::string suite = "armplan-v1";
  bool yaml = false;
  std::string id;
};

int cmd_suite_list(const SuiteArgs& a) {
  if (a.yaml) {
    std::cout << suite_file_yaml(a.suite);
    return 0;
  }
  std::cout << "problem suite " << a.suite << " (instance: FAMILY/PARAMETER/N; use as --scenario "
               "or --scenarios):\n";
  for (const SuiteEntry& e : suite_entries(a.suite)) {
    const Scenario s = resolve_scenario(e.id);
    std::cout << "  " << std::left << std::setw(22) << e.id << std::setw(4)
              << layout_of(s).dimension() << s.description << "\n";
  }
  return 0;
}

struct ParetoArgs {
  std::string scenario = "paper-free";
  std::string out;
  std::uint64_t seed = 1;
  int points = 12;
  int population = 52;
  bool no_evolutionary = false;
};

// `armplan pareto`: the time / path-cost front (src/app/pareto.hpp).
int cmd_pareto(const ParetoArgs& a) {
  const Scenario scenario = resolve_scenario(a.scenario);
  OutputDir out(a.out);  // checked before the work; removed again if nothing is written
  ParetoOptions o;
  o.points = a.points;
  o.seed = a.seed;
  o.population = a.population;
  o.evolutionary = !a.no_evolutionary;
  const ParetoResult r = pareto_front(scenario, o);
  std::cout << std::fixed << std::setprecision(4) << "paper weights' optimum: t_T " << r.weighted.t_T
            << " s, path cost " << r.weighted.path_cost << ", f " << r.weighted.fitness
            << (r.weighted.verified ? " (verified)" : " (NOT verified)") << "\n";
  auto show = [&](const char* name, const std::vector<FrontPoint>& set, double hv) {
    std::cout << name << ": " << set.size() << " verified non-dominated points, hypervolume " << hv
              << "\n";
    for (const FrontPoint& p : set)
      std::cout << "  t_T " << p.t_T << " s  path cost " << p.path_cost << "  peak "
                << p.peak_torque_ratio << "  " << p.method << "\n";
  };
  show("epsilon-constraint", r.epsilon, r.hv_epsilon);
  if (o.evolutionary) {
    show("NSGA-II", r.nsga2, r.hv_nsga2);
    show("MOEA/D", r.moead, r.hv_moead);
  }
  std::cout << "cost: the sweep " << r.epsilon_calls << " problem calls (its start included); "
            << "NSGA-II and MOEA/D " << r.evolutionary_evaluations << " evaluations each; "
            << "hypervolume reference (" << r.reference[0] << " s, " << r.reference[1] << ")\n";
  for (const std::string& f : write_pareto(r, scenario.name, out)) std::cout << "wrote " << f << "\n";
  return 0;
}

int cmd_suite_show(const SuiteArgs& a) {
  if (!is_suite_instance(a.id)) suite_instance(a.id);  // throws, naming the form
  std::cout << suite_instance_yaml(a.id) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"armplan: point-to-point trajectories for planar robot arms, many optimizers"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all");

  SolveArgs sa;
  auto* solve = app.add_subcommand("solve", "plan one trajectory");
  solve->add_option("--scenario", sa.scenario, "built-in name or YAML file")->capture_default_str();
  solve->add_option("--solver", sa.solver, "solver or chain, e.g. ga, ga>ipopt")->capture_default_str();
  add_integer(solve, "--seed", sa.seed, 0, kMaxSeed, "random seed");
  add_integer(solve, "--budget", sa.budget, 1, kMaxBudget,
              "problem calls (0 = default: the solver's own)");
  solve->add_option("--threads", sa.threads, "threads for parallel evaluation (default: all cores)")
      ->check(CLI::PositiveNumber);
  solve->add_option("--out", sa.out, "output folder")->required();
  solve->add_option("--param", sa.params, "solver setting KEY=VALUE (repeatable)");
  solve->add_flag("--plot", sa.plot, "also draw the solution's figures into --out");
  solve->add_option("--polish-top", sa.polish_top,
                    "in a chain, polish the K best distinct candidates of the stage before")
      ->check(CLI::PositiveNumber);

  std::string verify_path;
  auto* verify = app.add_subcommand("verify", "re-evaluate a saved solution.json");
  verify->add_option("solution", verify_path, "path to solution.json")->required();
  std::string verify_scenario;
  verify->add_option("--scenario", verify_scenario,
                     "the scenario file the solution was made on, to compare with the definition "
                     "it embeds (built-in scenarios and suite instances are rebuilt from their id)");

  auto* list = app.add_subcommand("list", "list scenarios and solvers");

  PaperArgs pa;
  auto* paper = app.add_subcommand("paper", "the paper's case study beside its Table 1");
  add_integer(paper, "--seeds", pa.seeds, 1, 1'000'000, "seeds per solver");
  paper->add_option("--solvers", pa.solvers, "comma-separated solvers or chains")->capture_default_str();
  paper->add_option("--threads", pa.threads, "threads (default: all cores)")->check(CLI::PositiveNumber);
  paper->add_option("--out", pa.out, "folder for the table and the best runs");
  paper->add_option("--polish-top", pa.polish_top, "see solve --polish-top")->check(CLI::PositiveNumber);

  ParetoArgs pe;
  auto* pareto = app.add_subcommand("pareto", "the trade-off front of time and path cost");
  pareto->add_option("--scenario", pe.scenario, "built-in name, suite instance or YAML file")->capture_default_str();
  pareto->add_option("--out", pe.out, "folder for front.csv, front.json and the figure")->required();
  add_integer(pareto, "--seed", pe.seed, 0, kMaxSeed, "random seed");
  pareto->add_option("--points", pe.points, "points of the epsilon-constraint sweep, both ends included")
      ->check(CLI::Range(2, 200))->capture_default_str();
  pareto->add_option("--population", pe.population, "NSGA-II and MOEA/D population (a multiple of 4)")
      ->check(CLI::Range(8, 100000))->capture_default_str();
  pareto->add_flag("--no-evolutionary", pe.no_evolutionary, "the sweep only (no NSGA-II, MOEA/D)");

  PlotArgs pl;
  auto* plot = app.add_subcommand("plot", "figures of a solution.json or of a bench folder");
  plot->add_option("path", pl.path, "DIR/solution.json or a bench folder")->required();
  plot->add_option("--out", pl.out, "folder for the figures (default: beside the solution, DIR/figures for a bench)");
  plot->add_option("--snapshots", pl.snapshots, "arm snapshots on the path")->check(CLI::Range(2, 200))->capture_default_str();
  plot->add_option("--frames", pl.frames, "frames of the GIF")->check(CLI::Range(2, 1000))->capture_default_str();

  bench::Config bc;
  BenchExtras bx;
  auto* bench = app.add_subcommand("bench", "solvers x scenarios x seeds, COCO-style tables");
  auto* scenarios_opt = bench->add_option("--scenarios", bc.scenarios, "comma-separated scenarios")
                            ->delimiter(',')
                            ->capture_default_str();
  bench->add_option("--solvers", bc.solvers, "comma-separated solvers or chains")->delimiter(',');
  bench->add_option("--solver-set", bx.solver_set, "a preset list of solvers: default");
  bench->add_option("--problem-suite", bx.problem_suite,
                    "every instance of a problem suite (armplan suite list), after --scenarios "
                    "if given");
  add_integer(bench, "--seeds", bc.seeds, 1, 1'000'000, "seeds 1..N per solver and scenario");
  add_integer(bench, "--budget", bc.budget, 1, kMaxBudget, "problem calls per run");
  bench->add_option("--out", bc.out, "output folder")->required();
  bench->add_flag("--resume", bc.resume, "skip the runs already in DIR/runs.jsonl");
  bench->add_option("--jobs", bc.jobs, "runs in parallel (default: all cores)")->check(CLI::PositiveNumber);
  bench->add_option("--polish-top", bc.polish_top, "see solve --polish-top")->check(CLI::PositiveNumber);
  bench->add_option("--ref", bx.refs, "f_ref: VALUE or SCENARIO=VALUE (default: best feasible run)")
      ->delimiter(',');
  bench->add_option("--references", bc.references,
                    "f_ref per instance from this file (checked on load), e.g. "
                    "suites/armplan-v1-references.json");
  bench->add_flag("--update-references", bc.update_references,
                  "write back the entries this bench's verified runs beat");
  bench->add_flag("--isolate", bc.isolate,
                  "every run in its own worker process (a crash or a timeout loses that run "
                  "only); without it, only the runs of solvers that are not thread-safe are");
  bench->add_option("--timeout", bc.timeout_s, "seconds per run before its worker process is "
                    "killed and the run recorded as timeout (every run in a worker process, as "
                    "with --isolate; default: none)")
      ->check(CLI::PositiveNumber);
  bench->add_option("--rank-timeout", bc.rank_timeout_s,
                    "under mpirun: seconds without a word from a rank before it is lost and its "
                    "run re-queued once")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);

  WorkerArgs wa;
  auto* worker = app.add_subcommand("bench-worker", "");  // hidden: started by bench
  worker->group("");
  worker->add_option("--scenario", wa.scenario)->required();
  worker->add_option("--solver", wa.solver)->required();
  add_integer(worker, "--seed", wa.seed, 0, kMaxSeed, "seed");
  add_integer(worker, "--budget", wa.budget, 0, kMaxBudget, "problem calls per run");
  add_integer(worker, "--polish-top", wa.polish_top, 1, 1'000'000, "see solve --polish-top");

  // `armplan references`: a bench preset that makes or improves a references
  // file: the strongest methods, long runs, several seeds.
  bench::Config rc;
  rc.solvers = {"ga>ipopt", "pagmo:cmaes>ipopt", "ga>nlopt:LD_SLSQP"};
  rc.seeds = 5;
  rc.budget = 32400;
  rc.update_references = true;
  BenchExtras rx;
  auto* references = app.add_subcommand("references", "make or improve a references file (long runs of the strongest methods)");
  auto* rscen = references->add_option("--scenarios", rc.scenarios, "comma-separated scenarios")->delimiter(',');
  references->add_option("--problem-suite", rx.problem_suite, "every instance of a problem suite");
  references->add_option("--solvers", rc.solvers, "comma-separated solvers")->delimiter(',')->capture_default_str();
  add_integer(references, "--seeds", rc.seeds, 1, 1'000'000, "seeds 1..N");
  add_integer(references, "--budget", rc.budget, 1, kMaxBudget, "problem calls per run");
  references->add_option("--jobs", rc.jobs, "runs in parallel (default: all cores)")->check(CLI::PositiveNumber);
  references->add_option("--work", rc.out, "bench folder of the runs (resumed when there)")->required();
  references->add_option("--out", rc.references, "the references file (merged when there)")->required();

  std::string report_dir, report_out;
  auto* reporter = app.add_subcommand("report", "one self-contained report.html of a bench folder");
  reporter->add_option("bench", report_dir, "bench folder")->required();
  reporter->add_option("--out", report_out, "the HTML file (default: BENCH/report.html)");

  std::string export_dir, export_out;
  auto* exporter = app.add_subcommand("export", "a bench folder in the IOHprofiler format (IOHanalyzer)");
  exporter->add_option("bench", export_dir, "bench folder")->required();
  exporter->add_option("--out", export_out, "output folder (default: BENCH/ioh)");

  SuiteArgs su;
  auto* suite = app.add_subcommand("suite", "the problem suite: list its instances, show one");
  suite->require_subcommand(1);
  auto* suite_list = suite->add_subcommand("list", "the instances of a suite");
  suite_list->add_option("--suite", su.suite, "suite name")->capture_default_str();
  suite_list->add_flag("--yaml", su.yaml, "print the suite file (suites/NAME.yaml)");
  auto* suite_show = suite->add_subcommand("show", "an instance as scenario YAML");
  suite_show->add_option("id", su.id, "instance id, e.g. obstacles/k2/3")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    report_error(e.what());
    return 2;
  }
  try {
    if (bench::mpi_launched() && !*bench && !*references && !*worker)
      throw InputError("under mpirun only `armplan bench` and `armplan references` run (every "
                       "rank would do the whole command)");
    if (*solve) return cmd_solve(sa);
    if (*verify) return cmd_verify(verify_path, verify_scenario);
    if (*list) return cmd_list();
    if (*paper) return cmd_paper(pa);
    if (*pareto) return cmd_pareto(pe);
    if (*bench) {
      bx.scenarios_given = scenarios_opt->count() > 0;
      return cmd_bench(bc, bx);
    }
    if (*references) {
      rx.scenarios_given = rscen->count() > 0;
      rc.resume = true;
      return cmd_bench(rc, rx);
    }
    if (*worker) return cmd_bench_worker(wa);
    if (*plot) return cmd_plot(pl);
    if (*suite_list) return cmd_suite_list(su);
    if (*exporter) return cmd_export(export_dir, export_out);
    if (*reporter) {
      const HtmlReportResult r = write_html_report(report_dir, report_out);
      std::cout << "wrote " << r.path << " (" << r.tables << " tables, " << r.figures
                << " figures)\n";
      return 0;
    }
    if (*suite_show) return cmd_suite_show(su);
  } catch (const InputError& e) {
    report_error(e.what());
    return 2;
  } catch (const std::exception& e) {
    // Not an error of the input: every rank says its own.
    std::cerr << "armplan: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
