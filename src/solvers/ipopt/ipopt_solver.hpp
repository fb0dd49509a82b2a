#pragma once

#include "armplan/optimizers/registry.hpp"

namespace armplan {

// "ipopt": constrained refinement of a start point (the previous stage's
// best, else the centre of the bounds) on the smooth constrained form, exact
// constraint Jacobian (analytic), limited-memory (L-BFGS) Hessian. The
// result is re-evaluated with the paper fitness; when Ipopt fails or does not
// improve the start's paper fitness, the start is returned and the status and
// message say so.
// Parameters: tol (1e-8), max_iter (budget), print_level (0),
// acceptable_tol (1e-6); from a start point also mu_strategy (monotone) and
// mu_init (1e-4), a warm start; and any Ipopt option as ipopt.NAME=VALUE.
// Budget: smooth-form evaluations (objective values); Ipopt is stopped at the
// iteration where it has used them.
void register_ipopt(Registry& registry);

}  // namespace armplan
