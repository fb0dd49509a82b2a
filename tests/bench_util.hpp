// Helpers of the tests that run a small bench.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "test_util.hpp"

namespace armplan::testing_util {

// A bench of these scenarios and solvers, seeds 1..seeds, `budget` calls a
// run, in `out`.
inline bench::Config bench_config(const std::filesystem::path& out,
                                  std::vector<std::string> scenarios,
                                  std::vector<std::string> solvers, int seeds, long budget) {
  bench::Config c;
  c.scenarios = std::move(scenarios);
  c.solvers = std::move(solvers);
  c.seeds = seeds;
  c.budget = budget;
  c.out = out.string();
  return c;
}

// bench::run with its progress discarded.
inline int run_quietly(const bench::Config& c) {
  std::ostringstream progress;
  return bench::run(c, progress);
}

// A hand-made run record of paper-free (the aggregates' oracle).
inline bench::RunRecord rec(const std::string& solver, std::uint64_t seed, double f, bool feasible, long evals,
              double time, std::vector<std::pair<long, double>> history) {
  bench::RunRecord r;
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
inline std::vector<bench::RunRecord> hand_runs() {
  return {rec("A", 1, 10.0, true, 1000, 1.0, {{100, 20}, {500, 10.5}, {900, 10.0}}),
          rec("A", 2, 10.05, true, 1000, 4.0, {{200, 11.5}, {800, 10.05}}),
          rec("A", 3, 9.0, false, 1000, 2.0, {{300, 9.0}})};
}

// A fresh folder of the bench tests.
inline std::filesystem::path fresh(const std::string& name) { return fresh_path("bench", name); }

}  // namespace armplan::testing_util
