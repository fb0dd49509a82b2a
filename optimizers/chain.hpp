// Chained (hybrid) runs: registry entries joined by '>' ("ga>ipopt"); each
// stage starts from the best point of the stage before. A stage may carry
// its own budget after a last ':' ("ga:16200>ipopt:2000").
//
// Budget split when a stage names none: without --budget each such stage
// uses its solver's default budget; with --budget B, what the explicit
// stages leave of B is shared by the others: local refiners (Ipopt, NLopt's
// local methods, Ceres) together get 10% of it, split evenly, and the global
// stages split the remaining 90% evenly (all local: an even split).
#pragma once

#include <string>
#include <vector>

#include "optimizers/registry.hpp"

namespace armplan {

struct StageSpec {
  std::string solver;
  long budget = 0;  // 0: not given
};

// Throws InputError on an empty stage or an unknown solver.
std::vector<StageSpec> parse_chain(const std::string& spec, const Registry& registry);

// Runs a single solver or a chain. The chain's result is the best point of
// all stages (a later stage never loses the earlier best), its counts the sum,
// its history the stages' histories laid end to end, `stages` each stage.
Result run_spec(const Registry& registry, const std::string& spec, const Problem& problem,
                const RunOptions& options);

}  // namespace armplan
