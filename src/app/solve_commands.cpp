// armplan solve, verify, list, pareto, plot.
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
  if (a.plot) {
    PlotOptions po;
    po.inputs = {out.path() / "solution.json", out.path() / "trajectory.csv"};
    print_plot_report(plot_solution(problem, r.x, scenario.name + ", " + a.solver + ", seed " +
                                                      std::to_string(a.seed),
                                    out.path().string(), po),
                      out.path().string());
  }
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
  po.inputs = {a.path, fs::path(a.path).parent_path() / "trajectory.csv"};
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


Command add_solve(CLI::App& app) {
  auto sa = std::make_shared<SolveArgs>();
  auto* solve = app.add_subcommand("solve", "plan one trajectory");
  add_problem_options(solve, *sa, "built-in name or YAML file");
  solve->add_option("--solver", sa->solver, "solver or chain, e.g. ga, ga>ipopt")->capture_default_str();
  add_integer(solve, "--budget", sa->budget, 1, kMaxBudget,
              "problem calls (0 = default: the solver's own)");
  solve->add_option("--threads", sa->threads, "threads for parallel evaluation (default: all cores)")
      ->check(CLI::PositiveNumber);
  solve->add_option("--out", sa->out, "output folder")->required();
  solve->add_option("--param", sa->params, "solver setting KEY=VALUE (repeatable)");
  solve->add_flag("--plot", sa->plot, "also draw the solution's figures into --out");
  solve->add_option("--polish-top", sa->polish_top,
                    "in a chain, polish the K best distinct candidates of the stage before")
      ->check(CLI::PositiveNumber);
  return {solve, [sa] { return cmd_solve(*sa); }};
}

Command add_verify(CLI::App& app) {
  auto path = std::make_shared<std::string>(), scenario = std::make_shared<std::string>();
  auto* verify = app.add_subcommand("verify", "re-evaluate a saved solution.json");
  verify->add_option("solution", *path, "path to solution.json")->required();
  verify->add_option("--scenario", *scenario,
                     "the scenario file the solution was made on, to compare with the definition "
                     "it embeds (built-in scenarios and suite instances are rebuilt from their id)");
  return {verify, [path, scenario] { return cmd_verify(*path, *scenario); }};
}

Command add_list(CLI::App& app) {
  return {app.add_subcommand("list", "list scenarios and solvers"), [] { return cmd_list(); }};
}

Command add_pareto(CLI::App& app) {
  auto pe = std::make_shared<ParetoArgs>();
  auto* pareto = app.add_subcommand("pareto", "the trade-off front of time and path cost");
  add_problem_options(pareto, *pe, "built-in name, suite instance or YAML file");
  pareto->add_option("--out", pe->out, "folder for front.csv, front.json and the figure")->required();
  pareto->add_option("--points", pe->points, "points of the epsilon-constraint sweep, both ends included")
      ->check(CLI::Range(2, 200))->capture_default_str();
  pareto->add_option("--population", pe->population, "NSGA-II and MOEA/D population (a multiple of 4)")
      ->check(CLI::Range(8, 100000))->capture_default_str();
  pareto->add_flag("--no-evolutionary", pe->no_evolutionary, "the sweep only (no NSGA-II, MOEA/D)");
  return {pareto, [pe] { return cmd_pareto(*pe); }};
}

Command add_plot(CLI::App& app) {
  auto pl = std::make_shared<PlotArgs>();
  auto* plot = app.add_subcommand("plot", "figures of a solution.json or of a bench folder");
  plot->add_option("path", pl->path, "DIR/solution.json or a bench folder")->required();
  plot->add_option("--out", pl->out, "folder for the figures (default: beside the solution, DIR/figures for a bench)");
  plot->add_option("--snapshots", pl->snapshots, "arm snapshots on the path")->check(CLI::Range(2, 200))->capture_default_str();
  plot->add_option("--frames", pl->frames, "frames of the GIF")->check(CLI::Range(2, 1000))->capture_default_str();
  return {plot, [pl] { return cmd_plot(*pl); }};
}

}  // namespace

void add_solve_commands(CLI::App& app, std::vector<Command>& out) {
  for (auto* add : {add_solve, add_verify, add_list, add_pareto, add_plot}) out.push_back(add(app));
}

}  // namespace armplan::cli
