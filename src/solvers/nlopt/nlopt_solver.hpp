#pragma once

#include "armplan/optimizers/registry.hpp"

namespace armplan {

// "nlopt:NAME" for any NLopt algorithm by its NLopt name (without the NLOPT_
// prefix), e.g. nlopt:GN_DIRECT_L, nlopt:LN_COBYLA, nlopt:LD_SLSQP, nlopt:AUGLAG.
//  - Methods that take inequality constraints (GN_ISRES, GN_ORIG_DIRECT(_L),
//    LN_COBYLA, LD_SLSQP, LD_MMA, LD_CCSAQ, AUGLAG*) get the smooth
//    constrained form; the LD_ ones with its exact gradient and Jacobian.
//  - Other derivative-free methods get the paper fitness, with +inf replaced
//    by the problem's graded finite penalty (Problem::penalized_fitness; for
//    the trajectory problem: a collision 1e3 + f_f + 1e3 x penetration depth,
//    an unreachable final posture 1e4 (1 + elbow excess)).
//  - Other gradient methods (LD_LBFGS, LD_TNEWTON*, LD_VAR*) get the
//    quadratic penalty F + mu sum max(0, c)^2, mu = 1e4 (param `mu`).
//  - GN_MLSL/GN_MLSL_LDS use LN_SBPLX as their local method (param `local`),
//    AUGLAG/AUGLAG_EQ use LD_LBFGS (param `local`); G_MLSL* likewise.
//  - LD_MMA/LD_CCSAQ: dual_ftol_rel 1e-8 and inner_maxeval 20 (params of the
//    same names); NLopt's defaults make them ~100x slower with 600 constraints.
//  - Local methods run without a start point start from the best of 100
//    uniform samples; global ones from the centre of the bounds.
// The budget is NLopt's maxeval (minus the start's samples). The best point
// ever evaluated is returned; NLopt's result codes map to Status
// (ROUNDOFF_LIMITED is `stalled`, not a failure).
void register_nlopt(Registry& registry);

}  // namespace armplan
