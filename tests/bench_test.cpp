// Benchmark aggregates against hand-computed values, and resuming a killed
// bench without losing or duplicating runs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "bench_util.hpp"
#include "test_util.hpp"

#include <algorithm>
#include <iterator>
#include <chrono>
#include <functional>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <tuple>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/bench/ioh.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/bench/tables.hpp"
#include "bench/writers.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"
#include "armplan/trajectory/scenario.hpp"

using namespace armplan;
using namespace armplan::bench;
namespace fs = std::filesystem;
using armplan::testing_util::slurp;

namespace {

RunRecord rec(const std::string& solver, std::uint64_t seed, double f, bool feasible, long evals,
              double time, std::vector<std::pair<long, double>> history) {
  RunRecord r;
  r.scenario = "paper-free";
  r.solver = solver;
  r.seed = seed;
  r.budget = 1000;
  r.fitness = f;
  r.feasible = feasible;
  r.evaluations = evals;
  r.counts.fitness = evals;
  r.calls.fitness = evals;
  r.wall_time_s = time;
  r.cpu_time_s = 0.1 + evals * 1e-3;  // 0.1 s to start, then 1 ms of CPU per call
  r.status = "budget_exhausted";
  for (const auto& [e, best] : history) {
    HistoryPoint h;
    h.evaluations = e;
    h.best = best;
    h.feasible = e % 200 == 0;
    h.calls.fitness = e - e / 4;  // penalized calls are stored with the fitness calls
    h.calls.smooth_value = e / 8;
    h.calls.smooth_derivatives = e / 4 - e / 8;
    h.cpu_seconds = 0.1 + e * 1e-3;  // not proportional to the calls
    r.history.push_back(h);
  }
  r.x = {1, 2, 3};
  return r;
}

// Solver A: two feasible runs and one whose final point failed verification.
std::vector<RunRecord> hand_runs() {
  return {rec("A", 1, 10.0, true, 1000, 1.0, {{100, 20}, {500, 10.5}, {900, 10.0}}),
          rec("A", 2, 10.05, true, 1000, 4.0, {{200, 11.5}, {800, 10.05}}),
          rec("A", 3, 9.0, false, 1000, 2.0, {{300, 9.0}})};
}

fs::path fresh(const std::string& name) { return armplan::testing_util::fresh_path("bench", name); }

}  // namespace

TEST(BenchAggregates, HandComputed) {
  const auto runs = hand_runs();
  // f_ref: the best feasible run (the infeasible 9.0 does not count).
  EXPECT_EQ(reference(runs), 10.0);
  const SolverSummary s = summarize(runs, 10.0);
  EXPECT_EQ(s.runs, 3);
  EXPECT_EQ(s.feasible, 2);
  EXPECT_DOUBLE_EQ(s.best, 10.0);
  EXPECT_DOUBLE_EQ(s.worst, 10.05);
  EXPECT_DOUBLE_EQ(s.median, 10.025);
  EXPECT_DOUBLE_EQ(s.mean, 10.025);
  EXPECT_NEAR(s.stddev, std::sqrt(2 * 0.025 * 0.025 / 1), 1e-12);
  EXPECT_DOUBLE_EQ(s.median_time_s, 2.0);
  // Targets 10 (1 + eps) for the ladder 1, 0.3, 0.1, 0.03, 0.01, 0.003, 0.001:
  //  20:    run 1 at 100, run 2 at 200, run 3 never (infeasible): (100+200+1000)/2
  //  13:    run 1 at 500, run 2 at 200:                           (500+200+1000)/2
  //  11:    run 1 at 500, run 2 at 800:                           (500+800+1000)/2
  //  10.3, 10.1: run 1 at 900, run 2 at 800:                      (900+800+1000)/2
  //  10.03, 10.01: run 1 at 900 only:                             (900+1000+1000)/1
  ASSERT_EQ(s.successes.size(), 7u);
  EXPECT_EQ(s.successes, (std::vector<int>{2, 2, 2, 2, 2, 1, 1}));
  const std::vector<double> art = {650, 850, 1150, 1350, 1350, 2900, 2900};
  EXPECT_EQ(s.aRT_on(Axis::evaluations), art);
  // No success: aRT infinite.
  EXPECT_TRUE(std::isinf(summarize(runs, 5.0).aRT_on(Axis::evaluations)[2]));  // target 5.5
  EXPECT_EQ(runtime(runs[0], 10.5, Axis::evaluations), 500.0);
  // Fitness-equivalent evaluations: run 1 reaches 10.5 at call 500, where it
  // had made 375 fitness, 62 smooth-value and 63 smooth-derivative calls
  // (rec() above): 375 + 2 x 62 + 3 x 63 = 688 with weights 2 and 3.
  EXPECT_EQ(runtime(runs[0], 10.5, Axis::fitness_equivalent, {2, 3}), 688.0);
  EXPECT_FALSE(runtime(runs[2], 100.0, Axis::fitness_equivalent, {2, 3}).has_value());
  // With unit weights fitness-equivalent evaluations are calls: aRT_fe = aRT.
  EXPECT_EQ(s.aRT_on(Axis::fitness_equivalent), art);
  EXPECT_FALSE(runtime(runs[2], 100.0, Axis::evaluations).has_value());
  // CPU seconds: 0.1 s, then 1 ms per call in rec(), so run 1 reaches 10.5
  // at 0.6 s; each of the 3 runs adds 0.1 s to the total (the unsuccessful
  // ones their whole CPU time, 1.1 s, as COCO counts them), so the aRT is the
  // evaluations' over 1000 plus 0.3 s over the successes (2, 2, 2, 2, 2, 1, 1),
  // not a rescaling of the evaluations.
  EXPECT_DOUBLE_EQ(*runtime(runs[0], 10.5, Axis::cpu_seconds), 0.6);
  const std::vector<int> succ = {2, 2, 2, 2, 2, 1, 1};
  for (size_t k = 0; k < art.size(); ++k) {
    EXPECT_NEAR(s.aRT_on(Axis::cpu_seconds)[k], art[k] / 1000 + 0.3 / succ[k], 1e-12) << k;
    // The bootstrap interval contains the estimate.
    EXPECT_LE(s.aRT_ci_on(Axis::cpu_seconds)[k].lower, s.aRT_on(Axis::cpu_seconds)[k]);
    EXPECT_GE(s.aRT_ci_on(Axis::cpu_seconds)[k].upper, s.aRT_on(Axis::cpu_seconds)[k]);
  }
  // Records without CPU stamps (written before them): no CPU axis, the
  // other axes unchanged.
  auto old = runs;
  for (RunRecord& r : old)
    for (HistoryPoint& h : r.history) h.cpu_seconds = NAN;
  const SolverSummary o = summarize(old, 10.0);
  EXPECT_TRUE(std::isnan(o.aRT_on(Axis::cpu_seconds)[0]));
  EXPECT_EQ(o.aRT_on(Axis::evaluations), art);
}

// The convergence curves read the one definition of success: a run whose
// answer fails verification reaches nothing, whatever its history holds.
// Three runs of A (f_ref 10): best-so-far 10 by call 500; an unverified
// answer with 8 at call 50; 11 by call 200. At the last grid point the
// best values are 10, +inf, 11: median 11 (10 if the unverified run's 8
// counted); the ECDF over the 16 targets 10 (1 + 10^(k/5)): 16 + 0 + 6 of 48.
TEST(BenchAggregates, CurvesCountNothingForAnUnverifiedAnswer) {
  const std::vector<RunRecord> runs = {rec("A", 1, 10.0, true, 1000, 1, {{100, 12.0}, {500, 10.0}}),
                                       rec("A", 2, 8.0, false, 1000, 1, {{50, 8.0}}),
                                       rec("A", 3, 11.0, true, 1000, 1, {{200, 11.0}})};
  const Curves c = curves(runs, {"A"}, 10.0);
  ASSERT_EQ(c.series.size(), 1u);
  EXPECT_EQ(c.series[0].median.back(), 11.0);
  EXPECT_DOUBLE_EQ(c.series[0].ecdf.back(), 22.0 / 48);
}

TEST(BenchAggregates, OutputsFromARunsFile) {
  const fs::path dir = fresh("outputs");
  fs::create_directories(dir);
  auto runs = hand_runs();
  runs.push_back(rec("B", 1, 12.0, true, 1000, 0.5, {{50, 12.0}}));
  {
    std::ofstream f(dir / "runs.jsonl");
    for (const RunRecord& r : runs) f << to_json(r).dump() << "\n";
  }
  const auto back = read_runs((dir / "runs.jsonl").string());
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(back[1].history, runs[1].history);
  EXPECT_EQ(back[1].history[1].cpu_seconds, runs[1].history[1].cpu_seconds);  // 0.8 s
  Config c;
  c.scenarios = {"paper-free"};
  c.solvers = {"B", "A", "C"};  // C asked for but never run
  c.seeds = 3;
  c.budget = 1000;
  c.out = dir.string();
  write_outputs(c, back);
  const std::string md = slurp(dir / "summary.md");
  for (const char* s : {"| **A** |", "| B |", "| C |", "Table 1", "13.14"})
    EXPECT_NE(md.find(s), std::string::npos) << s << "\n" << md;
  // Sorted by median: A (10.025) before B (12).
  EXPECT_LT(md.find("| **A** |"), md.find("| B |"));
  // The headline: A ranks 1, B 2 on the one scenario; B's median over all
  // runs is 12, A's 10.05 (10, 10.05, +inf): 12 / 10.05 = 1.1940.
  EXPECT_NE(md.find("**A** has the best mean rank over the 1 scenarios; the runner-up, B, ranks "
                    "1.00 places lower"), std::string::npos) << md;
  EXPECT_NE(md.find("1.1940 times A's"), std::string::npos) << md;
  // One scenario, A ahead on it: the gap's interval is [1, 1], a win.
  const auto summary_js = nlohmann::json::parse(slurp(dir / "summary.json"));
  EXPECT_EQ(summary_js["headline"]["tie"], false);
  EXPECT_EQ(summary_js["headline"]["winner"], "A");
  const std::string csv = slurp(dir / "summary.csv");
  EXPECT_NE(csv.find("paper-free,A,3,2,10.00000000,10.02500000,10.02500000,10.05000000,"),
            std::string::npos)
      << csv;
  // Per target: succ, aRT in evaluations, fitness-equivalent (unit weights), CPU s (HandComputed: aRT / 1000 + 0.3 / succ).
  EXPECT_NE(csv.find(",2,650.0,650.0,0.8000,2,850.0,850.0,1.0000,2,1150.0,1150.0,1.3000,2,1350.0,1350.0,1.5000,2,1350.0,1350.0,1.5000,1,2900.0,2900.0,3.2000,1,2900.0,2900.0,3.2000,"),
            std::string::npos)
      << csv;
  // ECDF over the 16 targets 10 (1 + 10^(k/5)), k = -15..0 (f_ref = 10, A's
  // best feasible run): by 1000 evaluations run 1 has reached all 16 (10.0),
  // run 2 the 12 with eps >= 0.005 (10.05), run 3 none (infeasible): 28/48;
  // by 100 only run 1's target 20 (eps = 1): 1/48.
  const std::string ecdf = slurp(dir / "ecdf.csv");
  EXPECT_NE(ecdf.find("paper-free,A,1000,0.583333\n"), std::string::npos) << ecdf;
  EXPECT_NE(ecdf.find("paper-free,A,100,0.020833\n"), std::string::npos) << ecdf;
  // B (12.0 at call 50) reaches eps = 1, 0.63, 0.40, 0.25 (targets 20 .. 12.51): 4/16.
  EXPECT_NE(ecdf.find("paper-free,B,1000,0.250000\n"), std::string::npos) << ecdf;
  EXPECT_EQ(ecdf.find("paper-free,C,"), std::string::npos);  // no runs, no curve
  // Convergence: best-so-far over the 3 seeds at 1000 is {10.0, 10.05, inf}
  // (run 3's answer fails verification: it reaches nothing, its 9.0 never
  // counts): quartiles 10.025, 10.05, inf; at 100 {20, inf, inf}: median inf.
  const std::string conv = slurp(dir / "convergence.csv");
  EXPECT_NE(conv.find("paper-free,A,1000,10.025000,10.050000,inf\n"), std::string::npos) << conv;
  EXPECT_NE(conv.find("paper-free,A,100,inf,inf,inf\n"), std::string::npos) << conv;
  // summary.json holds the same numbers as the tables, null for none.
  const auto js = nlohmann::json::parse(slurp(dir / "summary.json"));
  const auto& scen = js["scenarios"][0];
  EXPECT_EQ(scen["f_ref"], 10.0);
  EXPECT_EQ(scen["solvers"][0]["solver"], "A");
  EXPECT_EQ(scen["solvers"][0]["median"], 10.025);
  EXPECT_EQ(scen["solvers"][0]["aRT"], nlohmann::json({650.0, 850.0, 1150.0, 1350.0, 1350.0, 2900.0, 2900.0}));
  EXPECT_EQ(scen["solvers"][0]["successes"], nlohmann::json({2, 2, 2, 2, 2, 1, 1}));
  EXPECT_EQ(scen["solvers"][2]["solver"], "C");
  EXPECT_TRUE(scen["solvers"][2]["median"].is_null());
  // Significance: all runs with the infeasible one last, A {10, 10.05, inf}
  // (median 10.05) is the best; B {12} against it: U = 2 of 3 pairs, and
  // with n = 3, m = 1 every one of the 4 arrangements is as extreme: p = 1
  // (Holm over one comparison: 1). C has no runs: no test.
  EXPECT_EQ(scen["solvers"][0]["median_all"], 10.05);
  EXPECT_EQ(scen["solvers"][0]["is_best"], true);
  EXPECT_EQ(scen["solvers"][1]["p_vs_best"], 1.0);
  EXPECT_EQ(scen["solvers"][1]["not_worse"], true);
  EXPECT_TRUE(scen["solvers"][2]["p_vs_best"].is_null());
  EXPECT_NE(md.find("| **best** |"), std::string::npos);
  // runs.csv: header + one row per run.
  const std::string rc = slurp(dir / "runs.csv");
  EXPECT_EQ(std::count(rc.begin(), rc.end(), '\n'), 5);
}

TEST(BenchAggregates, TruncatedLastLineIsDropped) {
  const fs::path dir = fresh("trunc");
  fs::create_directories(dir);
  const auto runs = hand_runs();
  {
    std::ofstream f(dir / "runs.jsonl");
    f << to_json(runs[0]).dump() << "\n" << to_json(runs[1]).dump().substr(0, 40);
  }
  int dropped = 0;
  EXPECT_EQ(read_runs((dir / "runs.jsonl").string(), &dropped).size(), 1u);
  EXPECT_EQ(dropped, 1);
}

// Kill a real bench after its first runs land, resume it, and check that
// every (scenario, solver, seed) is there exactly once.
TEST(BenchResume, KilledBenchNeitherLosesNorDuplicates) {
  const fs::path dir = fresh("resume");
  Config c;
  c.scenarios = {"paper-free", "paper-obstacle"};
  c.solvers = {"ga", "random"};
  c.seeds = 4;
  c.budget = 3000;
  c.out = dir.string();
  c.jobs = 2;
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::ostringstream sink;
    try {
      run(c, sink);
    } catch (...) {
    }
    _exit(0);
  }
  // Wait until at least 2 runs are written, then kill it mid-flight. Only
  // lines that end in a newline count: a record being written is seen
  // partly (getline would count it, and read_runs rightly drops it).
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    std::ifstream in(dir / "runs.jsonl");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const long lines = std::count(text.begin(), text.end(), '\n');
    if (lines >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const size_t before = read_runs((dir / "runs.jsonl").string()).size();
  EXPECT_GE(before, 2u);
  EXPECT_LT(before, 16u) << "the bench finished before it could be killed";

  // Without --resume the folder is refused.
  std::ostringstream sink;
  EXPECT_THROW(run(c, sink), InputError);
  c.resume = true;
  run(c, sink);
  const auto runs = read_runs((dir / "runs.jsonl").string());
  EXPECT_EQ(runs.size(), 16u);
  std::set<std::string> keys;
  for (const RunRecord& r : runs) keys.insert(r.scenario + r.solver + std::to_string(r.seed));
  EXPECT_EQ(keys.size(), 16u);
  // Runs are reproducible from (scenario, solver, seed): a fresh bench of
  // one of them gives the same fitness.
  Config one = c;
  one.resume = false;
  one.out = fresh("one").string();
  one.solvers = {"ga"};
  one.scenarios = {"paper-obstacle"};
  one.seeds = 2;
  run(one, sink);
  const auto again = read_runs(one.out + "/runs.jsonl");
  ASSERT_EQ(again.size(), 2u);
  int matched = 0;
  for (const RunRecord& a : again)
    for (const RunRecord& r : runs)
      if (r.scenario == a.scenario && r.solver == a.solver && r.seed == a.seed) {
        EXPECT_EQ(r.fitness, a.fitness);
        EXPECT_EQ(r.x, a.x);
        ++matched;
      }
  EXPECT_EQ(matched, 2);
}

TEST(BenchErrors, BadInput) {
  std::ostringstream sink;
  Config c;
  c.scenarios = {"paper-free"};
  c.solvers = {"nope"};
  c.out = fresh("bad").string();
  EXPECT_THROW(run(c, sink), InputError);
  c.solvers = {"ga"};
  c.seeds = 0;
  EXPECT_THROW(run(c, sink), InputError);
  c.seeds = 1;
  c.scenarios = {"no-such-scenario"};
  EXPECT_THROW(run(c, sink), InputError);
  EXPECT_FALSE(fs::exists(c.out));
}

// Ipopt declares ThreadSafety::none: a parallel bench runs its jobs one at a
// time (Ipopt's own guard would fail a run that overlapped another) while
// the other worker goes on with thread-safe jobs.
TEST(BenchSchedule, NonThreadSafeSolversNeverOverlap) {
  const fs::path dir = fresh("schedule");
  Config c;
  c.scenarios = {"paper-free"};
  c.solvers = {"ipopt", "ga>ipopt", "random"};
  c.seeds = 3;
  c.budget = 300;
  c.jobs = 2;
  c.out = dir.string();
  std::ostringstream progress;
  ASSERT_NO_THROW(run(c, progress));
  const auto runs = read_runs((dir / "runs.jsonl").string());
  ASSERT_EQ(runs.size(), 9u);
  for (const RunRecord& r : runs) {
    EXPECT_EQ(r.evaluations, r.calls.total());
    EXPECT_EQ(r.calls.fitness + r.calls.penalized, r.counts.fitness);
    EXPECT_EQ(r.calls.smooth_value + r.calls.smooth_derivatives, r.counts.objective);
    if (r.solver != "random") {
      EXPECT_GT(r.calls.smooth_derivatives, 0) << r.solver;
    }
  }
}

// References: re-checked on load (the stored fitness must be the
// re-evaluated one and the point must pass verification), improved only by a
// verified, strictly better run; a bench takes f_ref from them.
TEST(References, CheckedOnLoadImprovedByVerifiedRuns) {
  const fs::path dir = fresh("refs");
  fs::create_directories(dir);
  const std::string path = (dir / "refs.json").string();
  // No file: an error, unless the caller is to make it (--update-references).
  EXPECT_THROW(load_references(path), InputError);
  EXPECT_TRUE(load_references(path, true).empty());
  // A verified point: ga>ipopt on paper/free.
  Config c;
  c.scenarios = {"paper/free"};
  c.solvers = {"ga>ipopt"};
  c.seeds = 1;
  c.budget = 4000;
  c.out = (dir / "bench").string();
  c.references = path;
  c.update_references = true;
  std::ostringstream sink;
  run(c, sink);
  References refs = load_references(path);
  ASSERT_EQ(refs.size(), 1u);
  const RunRecord run1 = read_runs(c.out + "/runs.jsonl").at(0);
  ASSERT_TRUE(run1.feasible);
  EXPECT_EQ(refs.at("paper/free").fitness, run1.fitness);
  EXPECT_EQ(refs.at("paper/free").x, run1.x);
  EXPECT_EQ(refs.at("paper/free").solver, "ga>ipopt");
  const auto summary = nlohmann::json::parse(slurp(fs::path(c.out) / "summary.json"));
  EXPECT_EQ(summary["scenarios"][0]["f_ref_from"], "references");
  EXPECT_EQ(summary["scenarios"][0]["f_ref"], run1.fitness);

  // Improvement: only a verified run with a strictly lower fitness.
  RunRecord better = run1, unverified = run1, equal = run1;
  better.fitness -= 0.5;
  better.solver = "x";
  unverified.fitness -= 1.0;
  unverified.feasible = false;
  References copy = refs;
  EXPECT_EQ(improve_references(copy, {equal, unverified}), 0);
  EXPECT_EQ(copy.at("paper/free").fitness, run1.fitness);
  EXPECT_EQ(improve_references(copy, {unverified, better, equal}), 1);
  EXPECT_EQ(copy.at("paper/free").solver, "x");

  // Tampering is caught on load, naming the instance.
  auto tampered = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(slurp(path));
    edit(j);
    const std::string bad = (dir / "bad.json").string();
    std::ofstream(bad) << j.dump();
    try {
      load_references(bad);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(tampered([](nlohmann::json& j) { j["references"]["paper/free"]["fitness"] = 11.0; })
                .find("'paper/free': stored fitness 11.0000000000, re-evaluated"),
            std::string::npos);
  EXPECT_NE(tampered([](nlohmann::json& j) { j["references"]["paper/free"]["x"].erase(0); })
                .find("'paper/free': x has 8 genes, the instance 9"),
            std::string::npos);
  // A point that fails verification: every segment at the shortest time
  // (torques far over their limits) with its own fitness stored.
  const std::string msg = tampered([](nlohmann::json& j) {
    auto& x = j["references"]["paper/free"]["x"];
    x[7] = 0.1;
    x[8] = 0.1;
    const TrajectoryProblem p(*builtin_scenario("paper-free"));
    const auto v = x.get<std::vector<double>>();
    j["references"]["paper/free"]["fitness"] = p.criteria(v.data()).fitness;
  });
  EXPECT_NE(msg.find("fails verification (continuous time)"), std::string::npos) << msg;
  // A point outside the search bounds (t1 below its 0.1 s bound), its own
  // fitness stored: rejected, naming the gene.
  const std::string outside = tampered([](nlohmann::json& j) {
    auto& x = j["references"]["paper/free"]["x"];
    x[7] = 0.05;
    const TrajectoryProblem p(*builtin_scenario("paper-free"));
    const auto v = x.get<std::vector<double>>();
    j["references"]["paper/free"]["fitness"] = p.criteria(v.data()).fitness;
  });
  EXPECT_NE(outside.find("'paper/free': x: gene 8"), std::string::npos) << outside;
  // The same instance twice (the parser would keep the last one): rejected.
  {
    const std::string text = slurp(path);
    const size_t open = text.find("\"paper/free\"");
    ASSERT_NE(open, std::string::npos);
    const size_t close = text.find('}', open);
    const std::string entry = text.substr(open, close + 1 - open);
    const std::string twice = text.substr(0, open) + entry + ",\n" + entry + text.substr(close + 1);
    try {
      parse_references(twice, "twice.json");
      ADD_FAILURE() << "a duplicate instance was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'paper/free' appears twice"), std::string::npos)
          << e.what();
    }
  }
}

// The IOHprofiler export, read back by a reader written from the format's
// description (three-line meta-data per dimension, its header key = value
// pairs; raw-data blocks that start with a "function evaluation" separation
// line): minimization (`maximization = F`: without it IOHanalyzer assumes
// maximization), integer function ids with the family as funcName, every
// run with its instance number, evaluations and verified best-so-far values
// as in runs.jsonl, each block ending with the run's last evaluation, and a
// run whose answer fails verification at Inf.
TEST(IohExport, ReadBackAgreesWithTheRuns) {
  const fs::path dir = fresh("ioh");
  Config c = armplan::testing_util::bench_config((dir / "bench"), {"obstacles/k1/1", "arms/n2/1", "obstacles/k2/3"}, {"ga", "random"}, 2, 600);
  armplan::testing_util::run_quietly(c);
  const auto runs = read_runs(c.out + "/runs.jsonl");
  ASSERT_EQ(runs.size(), 12u);
  // The bench measured what a smooth-form call costs on each instance: a
  // call with derivatives costs more than one with values.
  const auto weights = nlohmann::json::parse(slurp(fs::path(c.out) / "cost_weights.json"));
  for (const std::string& s : c.scenarios) {
    EXPECT_GT(weights[s]["smooth_value"].get<double>(), 0) << s;
    EXPECT_GT(weights[s]["smooth_derivatives"].get<double>(), weights[s]["smooth_value"].get<double>()) << s;
  }
  const std::vector<std::string> files = write_ioh(c, runs, (dir / "ioh").string());
  EXPECT_FALSE(files.empty());

  struct Entry {
    std::string func, name, alg, dat, maximization;
    int dim = 0;
    std::vector<std::tuple<int, long, double>> runs;  // instance, #FE, best
  };
  auto parse_info = [](const fs::path& p) {
    std::vector<Entry> out;
    std::ifstream in(p);
    std::string l1, l2, l3;
    while (std::getline(in, l1) && std::getline(in, l2) && std::getline(in, l3)) {
      Entry e;
      std::stringstream kv(l1);
      for (std::string pair; std::getline(kv, pair, ',');) {
        const size_t eq = pair.find('=');
        std::string k = pair.substr(0, eq), v = pair.substr(eq + 1);
        auto trim = [](std::string s) {
          s.erase(0, s.find_first_not_of(" '"));
          s.erase(s.find_last_not_of(" '") + 1);
          return s;
        };
        k = trim(k);
        v = trim(v);
        if (k == "funcId") e.func = v;
        if (k == "funcName") e.name = v;
        if (k == "maximization") e.maximization = v;
        if (k == "DIM") e.dim = std::stoi(v);
        if (k == "algId") e.alg = v;
      }
      EXPECT_EQ(l2[0], '%');
      std::stringstream rest(l3);
      std::getline(rest, e.dat, ',');
      for (std::string item; std::getline(rest, item, ',');) {
        const size_t colon = item.find(':'), bar = item.find('|');
        e.runs.emplace_back(std::stoi(item.substr(0, colon)),
                            std::stol(item.substr(colon + 1, bar - colon - 1)),
                            std::stod(item.substr(bar + 1)));
      }
      out.push_back(e);
    }
    return out;
  };
  auto parse_dat = [](const fs::path& p) {
    std::vector<std::vector<std::pair<long, double>>> blocks;
    std::ifstream in(p);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("\"function evaluation\"", 0) == 0) {
        blocks.emplace_back();
        continue;
      }
      std::stringstream ss(line);
      long e;
      std::string v;
      ss >> e >> v;
      if (blocks.empty()) continue;  // a record before any separation line: not a run
      blocks.back().emplace_back(e, v == "Inf" ? INFINITY : std::stod(v));
    }
    return blocks;
  };

  // Expected: per solver, family, dimension, the runs in bench order; the
  // instance numbers by family and dimension in the configuration's order.
  const std::map<std::string, std::pair<std::string, int>> where = {
      {"obstacles/k1/1", {"obstacles", 1}}, {"arms/n2/1", {"arms", 1}}, {"obstacles/k2/3", {"obstacles", 2}}};
  int checked = 0;
  for (const std::string& solver : c.solvers) {
    for (const auto& [family, id] : {std::pair<std::string, std::string>{"obstacles", "1"},
                                     {"arms", "2"}}) {
      const auto entries =
          parse_info(dir / "ioh" / solver / ("IOHprofiler_f" + id + "_" + family + ".info"));
      ASSERT_EQ(entries.size(), 1u);  // one dimension each (9 and 6)
      const Entry& e = entries[0];
      EXPECT_EQ(e.func, id);  // unquoted: a number
      EXPECT_EQ(e.name, family);
      EXPECT_EQ(e.maximization, "F");
      EXPECT_EQ(e.alg, solver);
      EXPECT_EQ(e.dim, std::string(family) == "arms" ? 6 : 9);
      const auto blocks = parse_dat(dir / "ioh" / solver / e.dat);
      ASSERT_EQ(blocks.size(), e.runs.size());
      size_t k = 0;
      // The export lists runs in the configuration's order (scenario, seed).
      for (const RunRecord& r : select(c, runs)) {
        if (r.solver != solver || where.at(r.scenario).first != family) continue;
        ASSERT_LT(k, blocks.size());
        EXPECT_EQ(std::get<0>(e.runs[k]), where.at(r.scenario).second);
        EXPECT_EQ(std::get<1>(e.runs[k]), r.evaluations);
        // A run that never saw a finite fitness (random sampling among the
        // obstacles may) has no improvement: its block is its last
        // evaluation at Inf.
        // A run whose answer fails verification reaches nothing either.
        const double final_best =
            r.history.empty() || !r.feasible ? INFINITY : r.history.back().best;
        EXPECT_EQ(std::get<2>(e.runs[k]), final_best);
        // The block: the history's improvements, then the last evaluation.
        std::vector<std::pair<long, double>> expected;
        if (r.feasible)
          for (const HistoryPoint& h : r.history) expected.emplace_back(h.evaluations, h.best);
        if (expected.empty() || expected.back().first < r.evaluations)
          expected.emplace_back(r.evaluations, final_best);
        EXPECT_EQ(blocks[k], expected) << r.scenario << " " << r.solver << " " << r.seed;
        ++k;
        ++checked;
      }
      EXPECT_EQ(k, blocks.size());
    }
  }
  EXPECT_EQ(checked, 12);
}

// The shipped references of armplan-v1 re-check on load (every point
// re-evaluated and verified by load_references) and are what the issue's
// independent model says for the paper: 11.813 free; with the obstacle at
// least the 99-sample optimum 17.068 (the verified point keeps the limits
// between the samples too, a little above it). Every instance has one.
TEST(References, ShippedFileOfTheSuite) {
  const References refs =
      load_references(std::string(ARMPLAN_SOURCE_DIR) + "/suites/armplan-v1-references.json");
  EXPECT_EQ(refs.size(), 82u);
  for (const auto& [id, r] : refs) {
    EXPECT_TRUE(armplan::is_suite_instance(id)) << id;
    EXPECT_TRUE(std::isfinite(r.fitness)) << id;
    EXPECT_FALSE(r.solver.empty()) << id;
  }
  EXPECT_NEAR(refs.at("paper/free").fitness, 11.813, 1e-3);
  EXPECT_GE(refs.at("paper/obstacle").fitness, 17.068);
  EXPECT_LE(refs.at("paper/obstacle").fitness, 17.068 * 1.01);
}

// Across scenarios, against hand-worked values: mean ranks with ties and
// their bootstrap interval, the aggregated ECDF of (run, target) pairs, aRT
// to 1% pooled by dimension.
TEST(BenchAcrossScenarios, RankingEcdfAndScaling) {
  auto summary = [](const std::string& scenario, double f_ref,
                    std::vector<std::pair<std::string, double>> medians) {
    ScenarioSummary s;
    s.scenario = scenario;
    s.f_ref = f_ref;
    for (const auto& [solver, m] : medians) {
      SolverSummary v;
      v.solver = solver;
      v.runs = 3;
      v.median_all = m;
      s.solvers.push_back(v);
    }
    return s;
  };
  // s1: A 10, B 11, C 12 -> 1, 2, 3; s2: A 12, B = C = 11 -> 3, 1.5, 1.5.
  const std::vector<ScenarioSummary> sums = {
      summary("obstacles/k1/1", 10, {{"A", 10}, {"B", 11}, {"C", 12}}),
      summary("obstacles/k1/2", 10, {{"A", 12}, {"B", 11}, {"C", 11}})};
  const std::vector<Rank> ranks = ranking(sums, 3);
  ASSERT_EQ(ranks.size(), 3u);  // best mean rank first
  EXPECT_EQ(ranks[0].solver, "B");
  EXPECT_DOUBLE_EQ(ranks[0].mean_rank, 1.75);
  EXPECT_EQ(ranks[1].solver, "A");
  EXPECT_DOUBLE_EQ(ranks[1].mean_rank, 2.0);
  EXPECT_EQ(ranks[2].solver, "C");
  EXPECT_DOUBLE_EQ(ranks[2].mean_rank, 2.25);
  // Resampling two scenarios: A's mean rank is 1 (s1 twice), 2 or 3 (s2 twice).
  EXPECT_EQ(ranks[1].ci.lower, 1.0);
  EXPECT_EQ(ranks[1].ci.upper, 3.0);
  EXPECT_EQ(ranks[1].scenarios, 2);
  // Headline: B wins, A is the runner-up. A's rank minus B's: s1 1 - 2 = -1,
  // s2 3 - 1.5 = 1.5, mean 0.25; resampled pairs give -1, 0.25 or 1.5, each
  // extreme with probability 1/4: the 95% interval is [-1, 1.5]. Fitness
  // ratios A / B: 10/11 and 12/11, median 1.
  // By family: both scenarios are of "obstacles": the same three ranks.
  const Table ft = family_table(sums);
  ASSERT_EQ(ft.rows.size(), 1u);
  EXPECT_EQ(ft.rows[0][0], "obstacles");
  EXPECT_EQ(ft.rows[0][1], "2");
  EXPECT_EQ(ft.rows[0][2].substr(0, 7), "B: 1.75");
  EXPECT_EQ(ft.rows[0][3].substr(0, 7), "A: 2.00");
  EXPECT_EQ(ft.rows[0][4].substr(0, 7), "C: 2.25");
  const Headline h = headline(sums, 3);
  EXPECT_EQ(h.winner, "B");
  EXPECT_EQ(h.runner_up, "A");
  EXPECT_EQ(h.scenarios, 2);
  EXPECT_DOUBLE_EQ(h.rank_gap, 0.25);
  EXPECT_DOUBLE_EQ(h.rank_gap_ci.lower, -1.0);
  EXPECT_DOUBLE_EQ(h.rank_gap_ci.upper, 1.5);
  // The interval contains 0: a tie, no winner named.
  EXPECT_TRUE(h.tie);
  EXPECT_DOUBLE_EQ(h.fitness_ratio, 1.0);
  EXPECT_NEAR(h.fitness_ratio_ci.lower, 10.0 / 11, 1e-12);
  EXPECT_NEAR(h.fitness_ratio_ci.upper, 12.0 / 11, 1e-12);

  // Runs: A on s1 reaches 10.0 at call 100 (all 16 targets), A on s2 is
  // infeasible; both of 9 genes; B on s1 reaches 10.2 at 400 of 1000.
  RunRecord a1 = rec("A", 1, 10.0, true, 1000, 1, {{100, 10.0}});
  a1.scenario = "obstacles/k1/1";
  a1.x.assign(9, 0);
  RunRecord a2 = rec("A", 1, 9.0, false, 1000, 1, {{50, 9.0}});
  a2.scenario = "obstacles/k1/2";
  a2.x.assign(9, 0);
  RunRecord b1 = rec("B", 1, 10.2, true, 1000, 1, {{400, 10.2}});
  b1.scenario = "obstacles/k1/1";
  b1.x.assign(9, 0);
  Config c;
  c.scenarios = {"obstacles/k1/1", "obstacles/k1/2"};
  c.solvers = {"A", "B"};
  const auto ecdfs = aggregated_ecdfs(c, {a1, a2, b1}, sums);
  ASSERT_EQ(ecdfs.size(), 6u);  // obstacles and all, on three axes
  for (const AggregatedEcdf& e : ecdfs) {
    ASSERT_EQ(e.fractions.size(), 2u);
    EXPECT_EQ(e.fractions[0].first, "A");
    EXPECT_DOUBLE_EQ(e.fractions[0].second.back(), 16.0 / 32);  // a1's 16 of 32 pairs
    // B (one run) reaches eps >= 0.02: 10^(k/5) >= 0.02 for k = -8..0: 9 of 16.
    EXPECT_DOUBLE_EQ(e.fractions[1].second.back(), 9.0 / 16);
    EXPECT_DOUBLE_EQ(e.fractions[0].second.front(), 0.0);  // nothing by 1 call
  }
  // aRT to 1% (10.1), pooled over the 9-gene runs: A: a1 at 100, a2 never
  // (1000): 1100 / 1; B: 10.2 > 10.1: no success.
  const auto sc = scaling(c, {a1, a2, b1}, sums);
  ASSERT_EQ(sc.size(), 2u);
  EXPECT_EQ(sc[0].dimension, 9);
  EXPECT_EQ(sc[0].runs, 2);
  EXPECT_EQ(sc[0].successes, 1);
  EXPECT_DOUBLE_EQ(sc[0].aRT_on(Axis::evaluations), 1100.0);
  // CPU (rec(): 0.1 s + 1 ms per call): a1 at 0.2 s, a2 its whole 1.1 s.
  EXPECT_DOUBLE_EQ(sc[0].aRT_on(Axis::cpu_seconds), 1.3);
  EXPECT_TRUE(std::isinf(sc[1].aRT_on(Axis::evaluations)));
  EXPECT_EQ(family_of("obstacles/k2/3"), "obstacles");
  EXPECT_EQ(family_of("paper/free"), "paper");
  EXPECT_EQ(family_of("paper-free"), "paper-free");
}

// Worker processes (Config::worker): a run in a worker gives the record the
// same run gives in this process (timing aside); a worker killed by a signal
// or past the timeout loses its run only, recorded with its status, and
// run() reports how many were lost. The worker here is a script that
// crashes on seed 2, sleeps on seed 3 and otherwise is armplan itself
// (after a line of its own on stdout: the record is the worker's last line).
TEST(BenchWorkers, SameRecordsCrashAndTimeout) {
  const fs::path dir = fresh("workers");
  fs::create_directories(dir);
  const fs::path script = dir / "worker.sh";
  {
    std::ofstream f(script);
    f << "#!/bin/sh\nprev=\nfor a in \"$@\"; do\n  if [ \"$prev\" = --seed ]; then seed=$a; fi\n"
         "  prev=$a\ndone\n"
         "if [ \"$seed\" = 2 ]; then kill -SEGV $$; fi\n"
         "if [ \"$seed\" = 3 ]; then exec sleep 120; fi\n"
         "echo 'a line a library printed to stdout'\n"
         "exec " << ARMPLAN_EXE << " \"$@\"\n";
  }
  fs::permissions(script, fs::perms::owner_all);
  Config c;
  c.scenarios = {"paper-free"};
  c.solvers = {"random", "ipopt"};
  c.seeds = 3;
  c.budget = 300;
  c.out = (dir / "bench").string();
  c.worker = script.string();
  c.isolate = true;
  // Ipopt's seed 1 must finish within it: about 1 s alone here, over 2 s
  // when ctest runs the pareto or hybrid tests beside it in CI.
  c.timeout_s = 6 * armplan::testing_util::time_scale();
  c.jobs = 2;
  std::ostringstream sink;
  EXPECT_EQ(run(c, sink), 4);  // seeds 2 and 3 of both solvers
  const auto runs = read_runs(c.out + "/runs.jsonl");
  ASSERT_EQ(runs.size(), 6u);
  for (const RunRecord& r : runs) {
    if (r.seed == 1) {
      // The record of the same run in this process.
      const RunRecord here = execute_job(c, r.scenario, r.solver, 1);
      EXPECT_EQ(r.status, here.status);
      EXPECT_EQ(r.x, here.x) << r.solver;
      EXPECT_EQ(r.fitness, here.fitness) << r.solver;
      EXPECT_EQ(r.calls, here.calls) << r.solver;
      EXPECT_EQ(r.history, here.history) << r.solver;
      EXPECT_TRUE(r.feasible) << r.solver;
    } else if (r.seed == 2) {
      EXPECT_EQ(r.status, "crashed: signal 11 (Segmentation fault)") << r.solver;
      EXPECT_FALSE(r.feasible);
    } else {
      std::ostringstream want;
      want << "timeout: killed after " << std::fixed << std::setprecision(1) << c.timeout_s << " s";
      EXPECT_EQ(r.status, want.str()) << r.solver;
      EXPECT_GE(r.wall_time_s, c.timeout_s);
      EXPECT_LT(r.wall_time_s, c.timeout_s + 18.0);
    }
  }
  // The lost runs are failures in the tables: 1 success of 3 per solver.
  const std::string md = armplan::testing_util::slurp(fs::path(c.out) / "summary.md");
  EXPECT_NE(md.find("| random | 1/3 |"), std::string::npos) << md;
}

// All pairs within a scenario, by hand: A = {1, 2, 3}, B = {4, 5, 6},
// C = {7, 8, 9} (three seeds each): every pair is fully separated, U = 9
// (each of a's 3 runs below each of b's 3), exact two-sided p = 2 / C(6, 3)
// = 0.1; Holm over the
// three pairs: 3 x 0.1, then max(2 x 0.1, 0.3), then max(0.1, 0.3): 0.3 each.
TEST(BenchAggregates, PairwiseRankSumWithHolm) {
  std::vector<RunRecord> runs;
  for (const auto& [solver, base] : std::vector<std::pair<std::string, double>>{{"A", 0}, {"B", 3}, {"C", 6}})
    for (int k = 1; k <= 3; ++k) runs.push_back(rec(solver, k, 10 + base + k, true, 1000, 1, {{100, 10 + base + k}}));
  Config c;
  c.scenarios = {"paper-free"};
  c.solvers = {"A", "B", "C"};
  c.seeds = 3;
  c.budget = 1000;
  const ScenarioSummary s = summarize_scenario(c, "paper-free", runs);
  ASSERT_EQ(s.pairs.size(), 3u);
  const std::vector<std::pair<std::string, std::string>> order = {{"A", "B"}, {"A", "C"}, {"B", "C"}};
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(s.pairs[k].a, order[k].first);
    EXPECT_EQ(s.pairs[k].b, order[k].second);
    EXPECT_DOUBLE_EQ(s.pairs[k].u, 9.0);  // every a below every b: 3 x 3 pairs
    EXPECT_NEAR(s.pairs[k].p, 0.1, 1e-12);
    EXPECT_NEAR(s.pairs[k].p_holm, 0.3, 1e-12);
  }
}

// Nothing lost, nothing invented: a resumed runs.jsonl
// with a duplicated record and no final newline keeps the first record of
// each run, is repaired before the next append, and the tables count each
// run once; a non-integer seed, a garbage config.json and an unwritable
// output are errors that name their file.
TEST(BenchResume, DuplicatesMissingNewlineBadSeedBadConfig) {
  const fs::path dir = fresh("dedupe");
  Config c;
  c.scenarios = {"paper-free"};
  c.solvers = {"random"};
  c.seeds = 1;
  c.budget = 200;
  c.out = dir.string();
  std::ostringstream sink;
  run(c, sink);
  const std::string one = armplan::testing_util::slurp(dir / "runs.jsonl");
  ASSERT_EQ(std::count(one.begin(), one.end(), '\n'), 1);
  RunRecord changed = read_runs((dir / "runs.jsonl").string())[0];
  changed.fitness += 1;  // a second record of the same run, different: must lose
  {
    std::ofstream f(dir / "runs.jsonl", std::ios::app);
    f << to_json(changed).dump();  // no final newline
  }
  c.seeds = 2;
  c.resume = true;
  std::ostringstream progress;
  run(c, progress);
  EXPECT_NE(progress.str().find("left out 1 duplicate records"), std::string::npos) << progress.str();
  const std::string text = armplan::testing_util::slurp(dir / "runs.jsonl");
  EXPECT_EQ(text.back(), '\n');
  const auto runs = read_runs((dir / "runs.jsonl").string());
  ASSERT_EQ(runs.size(), 2u);  // seed 1 once (the first record), seed 2
  EXPECT_EQ(runs[0].seed, 1u);
  EXPECT_NE(runs[0].fitness, changed.fitness);
  EXPECT_EQ(runs[1].seed, 2u);
  EXPECT_NE(armplan::testing_util::slurp(dir / "summary.md").find("| 2/2 |"), std::string::npos);
  // select() keeps the first record of a run whatever the file holds.
  std::vector<RunRecord> twice = runs;
  twice.push_back(changed);
  EXPECT_EQ(select(c, twice).size(), 2u);

  // A seed of 1.5 is not truncated to 1: the line is named.
  {
    nlohmann::json j = to_json(runs[0]);
    j["seed"] = 1.5;
    std::ofstream f(dir / "bad.jsonl");
    f << j.dump() << "\n" << to_json(runs[1]).dump() << "\n";
  }
  try {
    read_runs((dir / "bad.jsonl").string());
    ADD_FAILURE() << "a seed of 1.5 was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl: line 1 is not a run record (seed: not a whole number"),
              std::string::npos) << e.what();
  }
  // Every field by type and range, the field named (each line a record of
  // its own, then a valid last line: a bad line before the last is an error).
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> broken = {
      {[](nlohmann::json& j) { j["evaluations"] = 1e300; }, "evaluations: not a whole number"},
      {[](nlohmann::json& j) { j["budget"] = -5; }, "budget: out of range [0, 9223372036854775807]"},
      {[](nlohmann::json& j) { j["counts"]["fitness"] = 2.5; }, "counts.fitness: not a whole number"},
      {[](nlohmann::json& j) { j["calls"].erase("penalized"); }, "calls.penalized: missing"},
      {[](nlohmann::json& j) { j["wall_time_s"] = -1.0; }, "wall_time_s: out of range"},
      {[](nlohmann::json& j) { j["feasible"] = 1; }, "feasible: not true or false"},
      {[](nlohmann::json& j) { j["x"][2] = "0.5"; }, "x[2]: not a number"},
      {[](nlohmann::json& j) { j["history"][0] = {3}; }, "history[0]: not a list of 2, 6 or 7 values"},
      {[](nlohmann::json& j) {
         j["history"] = {{5, 1.0}, {4, 0.5}};
       }, "history[1][0]: calls go back"},
  };
  for (const auto& [edit, message] : broken) {
    nlohmann::json j = to_json(runs[0]);
    edit(j);
    {
      std::ofstream f(dir / "bad.jsonl");
      f << j.dump() << "\n" << to_json(runs[1]).dump() << "\n";
    }
    try {
      read_runs((dir / "bad.jsonl").string());
      ADD_FAILURE() << "read: " << message;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("line 1 is not a run record (" + message + ")"),
                std::string::npos) << e.what();
    }
  }
  // What to_json writes for a call without a CPU stamp (null) reads back as
  // no stamp, and an early two-value point reads as one without calls.
  {
    RunRecord r = runs[0];
    ASSERT_FALSE(r.history.empty());
    r.history[0].cpu_seconds = NAN;
    const RunRecord back = run_from_json(nlohmann::json::parse(to_json(r).dump()));
    EXPECT_TRUE(std::isnan(back.history[0].cpu_seconds));
    EXPECT_EQ(to_json(back).dump(), to_json(r).dump());
    nlohmann::json j = to_json(runs[0]);
    j["history"] = {{7, 2.5}};
    const RunRecord early = run_from_json(j);
    ASSERT_EQ(early.history.size(), 1u);
    EXPECT_EQ(early.history[0].evaluations, 7);
    EXPECT_EQ(early.history[0].best, 2.5);
    EXPECT_TRUE(std::isnan(early.history[0].cpu_seconds));
  }
  // A cost weight of the wrong type or sign: named, not read as 0 or thrown
  // raw; the file is left as it was.
  {
    const std::string kept = armplan::testing_util::slurp(dir / "cost_weights.json");
    for (const std::string bad : {"\"x\"", "-1", "0"}) {
      nlohmann::json w = nlohmann::json::parse(kept);
      w["paper-free"]["smooth_value"] = nlohmann::json::parse(bad);
      std::ofstream(dir / "cost_weights.json") << w.dump();
      try {
        run(c, sink);
        ADD_FAILURE() << "a cost weight of " << bad << " was accepted";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("cost_weights.json: 'paper-free'.smooth_value: expected a "
                                             "positive number"), std::string::npos) << e.what();
      }
      EXPECT_EQ(armplan::testing_util::slurp(dir / "cost_weights.json"), w.dump());
    }
    std::ofstream(dir / "cost_weights.json") << kept;
  }
  // A garbage config.json beside runs: an error, not an overwrite.
  {
    std::ofstream f(dir / "config.json");
    f << "{ not json";
  }
  try {
    run(c, sink);
    ADD_FAILURE() << "a garbage config.json was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("config.json: not valid JSON"), std::string::npos) << e.what();
  }
  EXPECT_EQ(armplan::testing_util::slurp(dir / "config.json"), "{ not json");
  // An output that cannot be written: the error names it, no temporary left.
  fs::create_directories(dir / "blocked.txt.tmp" / "x");  // the temporary's name is taken
  try {
    write_atomic(dir / "blocked.txt", "text");
    ADD_FAILURE() << "the write did not fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + (dir / "blocked.txt").string()),
              std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "blocked.txt"));
  // A full disk (the temporary is /dev/full, whose writes fail with ENOSPC):
  // the error says so, nothing is renamed into place, the temporary is gone.
  fs::create_symlink("/dev/full", dir / "full.txt.tmp");
  try {
    write_atomic(dir / "full.txt", "text");
    ADD_FAILURE() << "a write to a full disk did not fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + (dir / "full.txt").string() +
                                         " (No space left on device)"),
              std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "full.txt"));
  EXPECT_FALSE(fs::is_symlink(dir / "full.txt.tmp"));
}

// Readers re-check what they show: a record whose fitness is edited to 1.0
// (x unchanged), or whose x lost a gene, is an error naming its line for the
// post-processing reader (report, plot, export), for --resume and for
// --update-references, which then writes no references file. The untouched
// folder reads as it is.
TEST(BenchReaders, ATamperedRecordIsAnErrorNamingItsLine) {
  const fs::path dir = fresh("tampered");
  Config c;
  c.scenarios = {"paper-free"};
  c.solvers = {"ga"};
  c.seeds = 2;
  c.budget = 400;
  c.out = (dir / "bench").string();
  std::ostringstream sink;
  run(c, sink);
  EXPECT_EQ(open_bench(c.out).runs.size(), 2u);
  const fs::path runs = fs::path(c.out) / "runs.jsonl";
  const std::string original = slurp(runs);
  auto tamper = [&](const std::function<void(nlohmann::json&)>& edit) {
    std::istringstream in(original);
    std::string first, second;
    std::getline(in, first);
    std::getline(in, second);
    nlohmann::json j = nlohmann::json::parse(second);
    edit(j);
    std::ofstream(runs) << first << "\n" << j.dump() << "\n";
  };
  auto error_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  tamper([](nlohmann::json& j) { j["fitness"] = 1.0; });
  std::string e = error_of([&] { open_bench(c.out); });
  EXPECT_NE(e.find("runs.jsonl: line 2 (paper-free, ga, seed "), std::string::npos) << e;
  EXPECT_NE(e.find("): stored fitness 1, re-evaluated"), std::string::npos) << e;
  Config resume = c;
  resume.resume = true;
  resume.references = (dir / "refs.json").string();
  resume.update_references = true;
  e = error_of([&] { run(resume, sink); });
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "refs.json"));
  tamper([](nlohmann::json& j) { j["x"].erase(0); });
  e = error_of([&] { open_bench(c.out); });
  EXPECT_NE(e.find("line 2 (paper-free, ga, seed "), std::string::npos) << e;
  EXPECT_NE(e.find("): x has 8 genes, the scenario 9"), std::string::npos) << e;
}

// --resume is keyed by the definition: every record carries the fingerprint
// of its scenario's canonical definition; after the scenario file is edited
// (torque limits x 10), a resume is refused, naming the field that changed
// and its two values, and nothing is run.
TEST(BenchResume, AChangedScenarioDefinitionIsRefused) {
  const fs::path dir = fresh("definition");
  fs::create_directories(dir);
  const fs::path file = dir / "arm.yaml";
  Scenario s = *builtin_scenario("paper-free");
  std::ofstream(file) << scenario_to_yaml(s);
  Config c;
  c.scenarios = {file.string()};
  c.solvers = {"random"};
  c.seeds = 1;
  c.budget = 100;
  c.out = (dir / "bench").string();
  std::ostringstream sink;
  run(c, sink);
  const RunRecord r = read_runs(c.out + "/runs.jsonl").at(0);
  EXPECT_EQ(r.definition, definition_fingerprint(s));
  for (double& t : s.robot.torque_limits) t *= 10;
  std::ofstream(file) << scenario_to_yaml(s);
  c.seeds = 2;
  c.resume = true;
  try {
    run(c, sink);
    ADD_FAILURE() << "resumed on a changed definition";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.torque_limits: [45, 20, 5] -> [450, 200, 50]"),
              std::string::npos) << e.what();
  }
  EXPECT_EQ(read_runs(c.out + "/runs.jsonl").size(), 1u);
  // A record with no fingerprint (written before records had one, its
  // history not verified): not continued either.
  {
    nlohmann::json j = to_json(r);
    j.erase("definition");
    std::ofstream(c.out + "/runs.jsonl") << j.dump() << "\n";
  }
  std::ofstream(file) << scenario_to_yaml(*builtin_scenario("paper-free"));
  EXPECT_THROW(run(c, sink), InputError);
  EXPECT_EQ(read_runs(c.out + "/runs.jsonl").size(), 1u);
}

// The fields in which two canonical definitions differ, by key path
// (hand-written YAML: a nested list of maps, a field only one has).
TEST(Definitions, ChangesNameTheFieldPaths) {
  const std::string a =
      "name: x\nrobot:\n  lengths: [1, 1]\nobstacles:\n  - center: [0, 1]\n    radius: 0.3\n"
      "  - center: [1, 1]\n    radius: 0.2\n";
  const std::string b =
      "name: x\nrobot:\n  lengths: [1, 2]\nobstacles:\n  - center: [0, 1]\n    radius: 0.3\n"
      "  - center: [1, 1]\n    radius: 0.25\nvia_points: 2\n";
  const std::vector<std::string> expected{"robot.lengths: [1, 1] -> [1, 2]",
                                          "obstacles.2.radius: 0.2 -> 0.25",
                                          "via_points: (none) -> 2"};
  EXPECT_EQ(definition_changes(a, b), expected);
  EXPECT_TRUE(definition_changes(a, a).empty());
}
