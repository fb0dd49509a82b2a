// armplan bench, bench-worker, references, report, export, suite.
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
  bool scenarios_given = false, suite_given = false;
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
  if (a.suite_given) {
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
              << " planned runs have no result (lost to a crash, a timeout or a lost rank; status "
                 "in runs.jsonl); --resume runs them again\n";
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
  const std::vector<SuiteEntry> entries = suite_entries(a.suite);  // before any output
  std::cout << "problem suite " << a.suite << " (instance: FAMILY/PARAMETER/N; use as --scenario "
               "or --scenarios):\n";
  for (const SuiteEntry& e : entries) {
    const Scenario s = resolve_scenario(e.id);
    std::cout << "  " << std::left << std::setw(22) << e.id << std::setw(4)
              << layout_of(s).dimension() << s.description << "\n";
  }
  return 0;
}


int cmd_suite_show(const SuiteArgs& a) {
  if (!is_suite_instance(a.id)) suite_instance(a.id);  // throws, naming the form
  std::cout << suite_instance_yaml(a.id) << "\n";
  return 0;
}


Command add_bench(CLI::App& app) {
  auto bc = std::make_shared<bench::Config>();
  auto bx = std::make_shared<BenchExtras>();
  auto* bench = app.add_subcommand("bench", "solvers x scenarios x seeds, COCO-style tables");
  auto* scenarios_opt = bench->add_option("--scenarios", bc->scenarios, "comma-separated scenarios")
                            ->delimiter(',')
                            ->capture_default_str();
  bench->add_option("--solvers", bc->solvers, "comma-separated solvers or chains")->delimiter(',');
  bench->add_option("--solver-set", bx->solver_set, "a preset list of solvers: default");
  auto* suite_opt = bench->add_option("--problem-suite", bx->problem_suite,
                    "every instance of a problem suite (armplan suite list), after --scenarios "
                    "if given");
  add_integer(bench, "--seeds", bc->seeds, 1, 1'000'000, "seeds 1..N per solver and scenario");
  add_integer(bench, "--budget", bc->budget, 1, kMaxBudget, "problem calls per run");
  bench->add_option("--out", bc->out, "output folder")->required();
  bench->add_flag("--resume", bc->resume, "skip the runs already in DIR/runs.jsonl");
  bench->add_option("--jobs", bc->jobs, "runs in parallel (default: all cores)")->check(CLI::PositiveNumber);
  bench->add_option("--polish-top", bc->polish_top, "see solve --polish-top")->check(CLI::PositiveNumber);
  bench->add_option("--ref", bx->refs, "f_ref: VALUE or SCENARIO=VALUE (default: best feasible run)")
      ->delimiter(',');
  bench->add_option("--references", bc->references,
                    "f_ref per instance from this file (checked on load), e.g. "
                    "suites/armplan-v1-references.json");
  bench->add_flag("--update-references", bc->update_references,
                  "write back the entries this bench's verified runs beat");
  bench->add_flag("--isolate", bc->isolate,
                  "every run in its own worker process (a crash or a timeout loses that run "
                  "only); without it, only the runs of solvers that are not thread-safe are");
  bench->add_option("--timeout", bc->timeout_s, "seconds per run before its worker process is "
                    "killed and the run recorded as timeout (every run in a worker process, as "
                    "with --isolate; default: none)")
      ->check(CLI::PositiveNumber);
  bench->add_option("--rank-timeout", bc->rank_timeout_s,
                    "under mpirun: seconds without a word from a rank before it is lost and its "
                    "run re-queued once")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  return {bench,
          [bc, bx, scenarios_opt, suite_opt] {
            bx->scenarios_given = scenarios_opt->count() > 0;
            bx->suite_given = suite_opt->count() > 0;
            return cmd_bench(*bc, *bx);
          },
          true};
}

Command add_bench_worker(CLI::App& app) {
  auto wa = std::make_shared<WorkerArgs>();
  auto* worker = app.add_subcommand("bench-worker", "");  // hidden: started by bench
  worker->group("");
  worker->add_option("--scenario", wa->scenario)->required();
  worker->add_option("--solver", wa->solver)->required();
  add_integer(worker, "--seed", wa->seed, 0, kMaxSeed, "seed");
  add_integer(worker, "--budget", wa->budget, 0, kMaxBudget, "problem calls per run");
  add_integer(worker, "--polish-top", wa->polish_top, 1, 1'000'000, "see solve --polish-top");
  return {worker, [wa] { return cmd_bench_worker(*wa); }, true};
}

// `armplan references`: a bench preset that makes or improves a references
// file: the strongest methods, long runs, several seeds.
Command add_references(CLI::App& app) {
  auto rc = std::make_shared<bench::Config>();
  rc->solvers = {"ga>ipopt", "pagmo:cmaes>ipopt", "ga>nlopt:LD_SLSQP"};
  rc->seeds = 5;
  rc->budget = 32400;
  rc->update_references = true;
  auto rx = std::make_shared<BenchExtras>();
  auto* references = app.add_subcommand("references", "make or improve a references file (long runs of the strongest methods)");
  auto* rscen = references->add_option("--scenarios", rc->scenarios, "comma-separated scenarios")->delimiter(',');
  auto* rsuite = references->add_option("--problem-suite", rx->problem_suite, "every instance of a problem suite");
  references->add_option("--solvers", rc->solvers, "comma-separated solvers")->delimiter(',')->capture_default_str();
  add_integer(references, "--seeds", rc->seeds, 1, 1'000'000, "seeds 1..N");
  add_integer(references, "--budget", rc->budget, 1, kMaxBudget, "problem calls per run");
  references->add_option("--jobs", rc->jobs, "runs in parallel (default: all cores)")->check(CLI::PositiveNumber);
  references->add_option("--work", rc->out, "bench folder of the runs (resumed when there)")->required();
  references->add_option("--out", rc->references, "the references file (merged when there)")->required();
  return {references,
          [rc, rx, rscen, rsuite] {
            rx->scenarios_given = rscen->count() > 0;
            rx->suite_given = rsuite->count() > 0;
            rc->resume = true;
            return cmd_bench(*rc, *rx);
          },
          true};
}

Command add_report(CLI::App& app) {
  auto dir = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto* reporter = app.add_subcommand("report", "one self-contained report.html of a bench folder");
  reporter->add_option("bench", *dir, "bench folder")->required();
  reporter->add_option("--out", *out, "the HTML file (default: BENCH/report.html)");
  return {reporter, [dir, out] {
            const HtmlReportResult r = write_html_report(*dir, *out);
            std::cout << "wrote " << r.path << " (" << r.tables << " tables, " << r.figures
                      << " figures)\n";
            return 0;
          }};
}

Command add_export(CLI::App& app) {
  auto dir = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto* exporter = app.add_subcommand("export", "a bench folder in the IOHprofiler format (IOHanalyzer)");
  exporter->add_option("bench", *dir, "bench folder")->required();
  exporter->add_option("--out", *out, "output folder (default: BENCH/ioh)");
  return {exporter, [dir, out] { return cmd_export(*dir, *out); }};
}

Command add_suite(CLI::App& app) {
  auto su = std::make_shared<SuiteArgs>();
  auto* suite = app.add_subcommand("suite", "the problem suite: list its instances, show one");
  suite->require_subcommand(1);
  auto* suite_list = suite->add_subcommand("list", "the instances of a suite");
  suite_list->add_option("--suite", su->suite, "suite name")->capture_default_str();
  suite_list->add_flag("--yaml", su->yaml, "print the suite file (suites/NAME.yaml)");
  auto* suite_show = suite->add_subcommand("show", "an instance as scenario YAML");
  suite_show->add_option("id", su->id, "instance id, e.g. obstacles/k2/3")->required();
  return {suite, [su, suite_list] { return *suite_list ? cmd_suite_list(*su) : cmd_suite_show(*su); }};
}

}  // namespace

void add_bench_commands(CLI::App& app, std::vector<Command>& out) {
  for (auto* add : {add_bench, add_bench_worker, add_references, add_report, add_export, add_suite})
    out.push_back(add(app));
}

}  // namespace armplan::cli
