#pragma once

#include <string>
#include <vector>

#include "armplan/optimizers/registry.hpp"

namespace armplan {

// What an Ipopt run did (Result::report): each solve from the start, in
// order (hessian=auto: the dense BFGS, then L-BFGS where BFGS ended
// unsolved or without a verified improvement), and which answer was kept.
struct IpoptSolve {
  std::string hessian;  // lbfgs, bfgs or differences
  std::string status;   // Ipopt's ApplicationReturnStatus, by name
  int iterations = 0;
  double f = 0;         // the paper fitness of its final point (+inf: none)
};
struct IpoptRecord final : SolverReport {
  std::vector<IpoptSolve> solves;
  int kept = -1;  // the solve whose point is the answer; -1: the start was kept
};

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
