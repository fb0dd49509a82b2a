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
#include <atomic>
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
using namespace armplan::testing_util;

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
  EXPECT_NE(csv.find("\"paper-free\",\"A\",3,2,10.00000000,10.02500000,10.02500000,10.05000000,"),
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
  EXPECT_NE(ecdf.find("\"paper-free\",\"A\",1000,0.583333\n"), std::string::npos) << ecdf;
  EXPECT_NE(ecdf.find("\"paper-free\",\"A\",100,0.020833\n"), std::string::npos) << ecdf;
  // B (12.0 at call 50) reaches eps = 1, 0.63, 0.40, 0.25 (targets 20 .. 12.51): 4/16.
  EXPECT_NE(ecdf.find("\"paper-free\",\"B\",1000,0.250000\n"), std::string::npos) << ecdf;
  EXPECT_EQ(ecdf.find("\"paper-free\",\"C\","), std::string::npos);  // no runs, no curve
  // Convergence: best-so-far over the 3 seeds at 1000 is {10.0, 10.05, inf}
  // (run 3's answer fails verification: it reaches nothing, its 9.0 never
  // counts): quartiles 10.025, 10.05, inf; at 100 {20, inf, inf}: median inf.
  const std::string conv = slurp(dir / "convergence.csv");
  EXPECT_NE(conv.find("\"paper-free\",\"A\",1000,10.025000,10.050000,inf\n"), std::string::npos) << conv;
  EXPECT_NE(conv.find("\"paper-free\",\"A\",100,inf,inf,inf\n"), std::string::npos) << conv;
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

// A worker script in `dir`: `body` (shell lines that see the run's $seed),
// then armplan itself.
static fs::path worker_script(const fs::path& dir, const std::string& body) {
  fs::create_directories(dir);
  const fs::path script = dir / "worker.sh";
  {
    std::ofstream f(script);
    f << "#!/bin/sh\nprev=\nfor a in \"$@\"; do\n  if [ \"$prev\" = --seed ]; then seed=$a; fi\n"
         "  prev=$a\ndone\n"
      << body << "exec " << ARMPLAN_EXE << " \"$@\"\n";
  }
  fs::permissions(script, fs::perms::owner_all);
  return script;
}

// Worker processes (Config::worker): a run in a worker gives the record the
// same run gives in this process (timing aside); a worker killed by a signal
// or past the timeout loses its run only, recorded with its status, and
// run() reports how many were lost. The worker here is a script that
// crashes on seed 2, sleeps on seed 3 and otherwise is armplan itself
// (after a line of its own on stdout: the record is the worker's last line).
TEST(BenchWorkers, SameRecordsCrashAndTimeout) {
  const fs::path dir = fresh("workers");
  const fs::path script = worker_script(dir,
                                        "if [ \"$seed\" = 2 ]; then kill -SEGV $$; fi\n"
                                        "if [ \"$seed\" = 3 ]; then exec sleep 120; fi\n"
                                        "echo 'a line a library printed to stdout'\n");
  Config c = bench_config((dir / "bench"), {"paper-free"}, {"random", "ipopt"}, 3, 300);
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

// A run lost with its worker (killed by a signal) is run again by --resume:
// the first bench exits non-zero with the run missing, the resumed one gives
// it the record the same run gives in this process, and exits 0.
TEST(BenchWorkers, ALostRunIsRunAgainOnResume) {
  const fs::path dir = fresh("workers-retry");
  const fs::path script = worker_script(dir, "if [ \"$seed\" = 2 ]; then kill -KILL $$; fi\n");
  Config c = bench_config((dir / "bench"), {"paper-free"}, {"random"}, 3, 300);
  c.worker = script.string();
  c.isolate = true;
  EXPECT_EQ(run_quietly(c), 1);  // seed 2 has no result
  auto runs = read_runs(c.out + "/runs.jsonl");
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_TRUE(is_lost(runs[1]) || is_lost(runs[0]) || is_lost(runs[2]));
  c.worker = ARMPLAN_EXE;
  c.resume = true;
  EXPECT_EQ(run_quietly(c), 0);
  runs = read_runs(c.out + "/runs.jsonl");
  ASSERT_EQ(runs.size(), 3u);  // the lost record replaced, not kept beside
  std::set<std::uint64_t> seeds;
  for (const RunRecord& r : runs) {
    EXPECT_FALSE(is_lost(r)) << r.seed;
    seeds.insert(r.seed);
    if (r.seed != 2) continue;
    const RunRecord here = execute_job(c, r.scenario, r.solver, 2);
    EXPECT_EQ(r.x, here.x);
    EXPECT_EQ(r.fitness, here.fitness);
    EXPECT_EQ(r.history, here.history);
  }
  EXPECT_EQ(seeds, (std::set<std::uint64_t>{1, 2, 3}));
}

// Config::stop (Python's Ctrl-C): the run under way ends at its next problem
// call and is not recorded, no further run starts, run() throws and writes
// no summary; the runs completed before stay, and --resume does the rest.
TEST(BenchStop, TheRunUnderWayEndsAndIsNotRecorded) {
  const fs::path dir = fresh("stop");
  std::atomic<bool> stop{false};
  const long budget = static_cast<long>(150000 / armplan::testing_util::time_scale());  // ~1 s a run
  Config c = bench_config(dir, {"paper-free"}, {"ga"}, 3, budget);
  c.jobs = 1;
  c.stop = &stop;
  std::exception_ptr error;
  std::chrono::steady_clock::time_point stopped_at, returned_at;
  std::thread bench([&] {
    try {
      run_quietly(c);
    } catch (...) {
      error = std::current_exception();
    }
    returned_at = std::chrono::steady_clock::now();
  });
  const fs::path runs = dir / "runs.jsonl";
  while (!fs::exists(runs) || read_runs(runs.string()).empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  stop = true;
  stopped_at = std::chrono::steady_clock::now();
  bench.join();
  EXPECT_TRUE(error != nullptr);
  const auto kept = read_runs(runs.string());
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].seed, 1u);
  EXPECT_EQ(kept[0].evaluations, budget);  // the completed run, whole
  EXPECT_FALSE(fs::exists(dir / "summary.md"));
  // The second run was stopped, not waited for: the bench returned in a
  // small part of the time one run takes.
  const double after = std::chrono::duration<double>(returned_at - stopped_at).count();
  EXPECT_LT(after, 0.5 * kept[0].wall_time_s) << after << " s after the stop";
  c.stop = nullptr;
  c.resume = true;
  EXPECT_EQ(run_quietly(c), 0);
  const auto all = read_runs(runs.string());
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[1].x, execute_job(c, "paper-free", "ga", all[1].seed).x);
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
