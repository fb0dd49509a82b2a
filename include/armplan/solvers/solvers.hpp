// Every solver armplan knows, in one registry. The backends (NLopt, Ipopt,
// Ceres, pagmo) register themselves here; the core never includes their
// headers. A backend left out at configure time (-DARMPLAN_WITH_PAGMO=OFF,
// ...) is simply absent: `armplan list` shows what was built.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "armplan/optimizers/registry.hpp"

namespace armplan {

// The registry with every built-in solver and every solver registered since
// (register_solver); shared by `solve`, `bench`, chains and the Python module.
const Registry& default_registry();

// Adds a solver of your own to default_registry(), so that it runs by name
// in solve, bench and chains ("ga>my-es") like a built-in one
// (examples/custom-solver, docs/extending.md). `names`: the names it lists
// (default: {key}). Throws InputError when the name is taken (unless
// `replace`) or malformed.
void register_solver(const std::string& key, const std::string& description,
                     Registry::Factory factory, std::vector<std::string> names = {},
                     bool replace = false);

// pagmo's multi-objective algorithms, "nsga2" or "moead", on two objectives
// to minimize over the box [lower, upper]: the final population (its decision
// vectors), after `evaluations` calls of `objectives` (rounded down to whole
// generations of `population`; nsga2 needs a multiple of 4). For
// `armplan pareto`. Throws InputError when pagmo is not built or the
// algorithm is unknown.
std::vector<std::vector<double>> evolve_two_objectives(
    const std::string& algorithm, const std::vector<double>& lower,
    const std::vector<double>& upper,
    const std::function<std::array<double, 2>(const double*)>& objectives, long evaluations,
    int population, std::uint64_t seed);

// The backends this build has ("nlopt", "ipopt", "ceres", "pagmo").
std::vector<std::string> built_backends();

}  // namespace armplan
