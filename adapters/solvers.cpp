#include "adapters/solvers.hpp"

#include "adapters/ceres/ceres_solver.hpp"
#include "adapters/ipopt/ipopt_solver.hpp"
#include "adapters/nlopt/nlopt_solver.hpp"
#include "adapters/pagmo/pagmo_solver.hpp"
#include "ga/ga.hpp"

namespace armplan {

const Registry& default_registry() {
  static const Registry registry = [] {
    Registry r;
    register_ga(r);
    register_random_search(r);
    register_ipopt(r);
    register_nlopt(r);
    register_ceres(r);
    register_pagmo(r);
    return r;
  }();
  return registry;
}

}  // namespace armplan
