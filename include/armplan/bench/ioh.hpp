// Export of a bench to the IOHprofiler data format (as IOHanalyzer reads it:
// meta-data .info files and raw .dat files), so that armplan runs can be
// loaded into IOHanalyzer. One "function" per instance family (a suite id
// "obstacles/k2/3" belongs to family "obstacles"; any other scenario is a
// family of its own), numbered 1, 2, ... in the bench's order (funcId, with
// the family as funcName), its instances numbered 1, 2, ... in the bench's
// order within each dimension (the number of genes), one folder per solver
// (its algId), `maximization = F`. Values are the verified best-so-far paper
// fitness at the exact call of each improvement, the one definition every
// table reads (include/armplan/core/evaluation_log.hpp); each run's block ends with its
// last evaluation, as the format requires for runs that miss the final
// target; a run whose answer fails the dense verification is its last
// evaluation at Inf.
//
//   OUT/<solver tag>/IOHprofiler_f<id>_<family>.info
//   OUT/<solver tag>/data_f<id>_<family>/IOHprofiler_f<id>_DIM<d>.dat
#pragma once

#include <string>
#include <vector>

#include "armplan/bench/bench.hpp"

namespace armplan::bench {

// Writes the export of `runs` (those of `config`) to `out`; returns the
// files written, relative to `out`.
std::vector<std::string> write_ioh(const Config& config, const std::vector<RunRecord>& runs,
                                   const std::string& out);


}  // namespace armplan::bench
