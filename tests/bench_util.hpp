// Helpers of the tests that run a small bench.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"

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

}  // namespace armplan::testing_util
