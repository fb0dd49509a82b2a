// libFuzzer target: the solution.json reader and `armplan verify`'s check
// (parse_solution, check_solution). Oracle: only InputError escapes; a file
// that is read is checked to a verdict without a crash or a sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>

#include "armplan/solution/solution.hpp"
#include "armplan/core/input_error.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armplan;
  if (size > kMaxSolutionBytes) return 0;  // refused unread by load_solution
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const SolutionFile f = parse_solution(text, "fuzz.json");
    if (!fuzz::cheap(f.scenario)) return 0;
    const TrajectoryProblem problem(f.scenario);
    const SolutionCheck c = check_solution(problem, f, "fuzz.json");
    // The verdict's own numbers: a check of genes that are in bounds and
    // agree cannot report a difference in the genes.
    for (const std::string& d : c.differences)
      if (d.empty()) fuzz::finding("an empty difference line");
  } catch (const InputError&) {
  }
  return 0;
}
