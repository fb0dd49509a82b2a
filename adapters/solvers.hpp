// Every solver armplan knows, in one registry. The backends (NLopt, Ipopt,
// Ceres, pagmo) register themselves here; the core never includes their
// headers. A backend left out at configure time (-DARMPLAN_WITH_PAGMO=OFF,
// ...) is simply absent: `armplan list` shows what was built.
#pragma once

#include <string>
#include <vector>

#include "optimizers/registry.hpp"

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

// The backends this build has ("nlopt", "ipopt", "ceres", "pagmo").
std::vector<std::string> built_backends();

}  // namespace armplan
