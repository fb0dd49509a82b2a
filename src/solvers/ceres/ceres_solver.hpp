#pragma once

#include "armplan/optimizers/registry.hpp"

namespace armplan {

// "ceres:lbfgs", "ceres:bfgs", "ceres:ncg": Ceres' GradientProblemSolver
// (line search) on a smooth penalized objective
//   P(y) = F(x(y)) + mu sum_i max(0, c_i(x(y)))^2,
// with the bounds removed by the smooth transform
//   x_i = m_i + h_i sin(y_i)   (m: centre, h: half-width of the bounds),
// gradients by the chain rule through the problem's exact Jacobian. mu is raised by
// continuation, 1e1, 1e2, ..., 1e6 (param mu_max), each stage warm-started.
// Start: x0, else the best of 100 uniform samples. Budget: objective
// evaluations, shared evenly by the continuation stages.
void register_ceres(Registry& registry);

}  // namespace armplan
