// Solvers by spec: one registry entry ("ga", "nlopt:LD_SLSQP") or a chain of
// them joined by '>' ("ga>ipopt"); each stage starts from the best point of
// the stages before. A stage may carry its own budget after a last ':'
// ("ga:16200>ipopt:2000").
//
// Budget split when a stage names none: without --budget each such stage
// uses its solver's default budget; with --budget B, what the explicit
// stages leave of B is shared by the others: local refiners (Ipopt, NLopt's
// local methods, Ceres) together get 10% of it, split evenly, and the global
// stages split the remaining 90% evenly (all local: an even split).
//
// Parameters are KEY=VALUE, scoped to a stage as STAGE.KEY=VALUE
// ("ga.population=100", "ipopt.tol=1e-9"). An unscoped key goes to the one
// stage that declares it; it is an error when no stage or more than one
// (different) stage declares it.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "armplan/optimizers/registry.hpp"

namespace armplan {

struct StageSpec {
  std::string solver;
  long budget = 0;  // 0: not given
};

// Throws InputError on an empty stage or an unknown solver.
std::vector<StageSpec> parse_chain(const std::string& spec, const Registry& registry);

// The configured solver of a spec: the registry's solver itself, or a chain.
// A chain's result is the best point of all stages (verified first, then
// paper fitness), its history and counts those of the whole chain (from its
// own evaluation log), `stages` each stage's result with its parameters.
// Throws InputError for a bad spec or bad parameters, before any run.
std::unique_ptr<Optimizer> make_solver(const Registry& registry, const std::string& spec,
                                       const std::map<std::string, std::string>& params = {});

// make_solver(...)->minimize(problem, options).
Result run_spec(const Registry& registry, const std::string& spec, const Problem& problem,
                const RunOptions& options, const std::map<std::string, std::string>& params = {});

}  // namespace armplan
