// Every solver armplan knows, in one registry. The backends (NLopt, Ipopt,
// Ceres, pagmo) register themselves here; the core never includes their headers.
#pragma once

#include "optimizers/registry.hpp"

namespace armplan {

// The registry with every built-in solver (built once, then shared read-only).
const Registry& default_registry();

}  // namespace armplan
