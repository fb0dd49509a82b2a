#pragma once

#include "armplan/optimizers/registry.hpp"

namespace armplan {

// pagmo2's algorithms on the same problem: pagmo:sga, pagmo:de, pagmo:sade,
// pagmo:cmaes, pagmo:pso, pagmo:xnes, pagmo:gaco. pagmo's default settings,
// except force_bounds = true for cmaes and xnes (the problem is undefined
// outside its bounds). Population (param `population`; defaults: 50, cmaes and
// xnes 20, gaco 64 since its kernel is 63) and generations =
// (budget - population) / population. gaco takes constraints and gets the
// smooth constrained form; the others get the paper fitness with +inf
// replaced by the problem's graded finite penalty (Problem::penalized_fitness).
// A start point x0 replaces one member of the initial population.
void register_pagmo(Registry& registry);

}  // namespace armplan
