// libFuzzer target: the runs.jsonl reader (parse_runs) and what a bench
// makes of the records it reads (select, the per-solver aggregates). Oracle:
// only InputError escapes the reader; the records it accepts aggregate
// without a crash or a sanitizer report, and read back from their own JSON
// lines they are the same records.
#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <string>

#include "armplan/bench/bench.hpp"
#include "armplan/core/input_error.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armplan;
  using namespace armplan::bench;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<RunRecord> runs;
  int dropped = 0;
  try {
    runs = parse_runs(text, "fuzz/runs.jsonl", &dropped);
  } catch (const InputError&) {
    return 0;
  }
  std::string again;
  for (const RunRecord& r : runs) again += to_json(r).dump() + "\n";
  std::vector<RunRecord> back;
  try {
    back = parse_runs(again, "fuzz/runs.jsonl (written back)");
  } catch (const InputError& e) {
    fuzz::finding(std::string("armplan cannot read back the records it accepted: ") + e.what());
  }
  if (back.size() != runs.size()) fuzz::finding("records lost in the round trip");
  for (size_t i = 0; i < runs.size(); ++i)
    if (to_json(back[i]).dump() != to_json(runs[i]).dump())
      fuzz::finding("a record reads back as another one");
  // The aggregates of what was read: one scenario's summary and curves over
  // all the records (their scenarios mixed: the code paths, not the numbers).
  // One target and few records: the bootstrap's 1000 resamples are most of
  // the time per input.
  if (runs.empty() || runs.size() > 8) return 0;
  std::vector<std::string> solvers;
  for (const RunRecord& r : runs)
    if (std::find(solvers.begin(), solvers.end(), r.solver) == solvers.end()) solvers.push_back(r.solver);
  const double f_ref = reference(runs);
  const SolverSummary s = summarize(runs, f_ref, {0.1});
  if (s.runs != static_cast<int>(runs.size())) fuzz::finding("summary: runs miscounted");
  if (s.feasible < 0 || s.feasible > s.runs) fuzz::finding("summary: feasible runs out of range");
  curves(runs, solvers, f_ref);
  criteria_medians(runs, solvers);
  return 0;
}
