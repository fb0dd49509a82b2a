#pragma once

#include "optimizers/registry.hpp"

namespace armplan {

// "nlopt:NAME" for any NLopt algorithm by its NLopt name (without the NLOPT_
// prefix), e.g. nlopt:GN_DIRECT_L, nlopt:LN_COBYLA, nlopt:LD_SLSQP, nlopt:AUGLAG.
//  - Methods that take inequality constraints (GN_ISRES, GN_ORIG_DIRECT(_L),
//    LN_COBYLA, LD_SLSQP, LD_MMA, LD_CCSAQ, AUGLAG*) get the smooth
//    constrained form; the LD_ ones with its exact gradient and Jacobian.
//  - Other derivative-free methods get the paper fitness, with +inf (collision
//    or an unreachable final posture) replaced by the finite penalty 1e6
//    (param `penalty`).
//  - Other gradient methods (LD_LBFGS, LD_TNEWTON*, LD_VAR*) get the
//    quadratic penalty F + mu sum max(0, c)^2, mu = 1e4 (param `mu`).
//  - GN_MLSL/GN_MLSL_LDS use LN_SBPLX as their local method (param `local`),
//    AUGLAG/AUGLAG_EQ use LD_LBFGS (param `local`); G_MLSL* likewise.
// The budget is NLopt's maxeval. The best point ever evaluated is returned.
void register_nlopt(Registry& registry);

}  // namespace armplan
