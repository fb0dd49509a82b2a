#include "armplan/solvers/solvers.hpp"

#include "armplan/ga/ga.hpp"
#include "optimizers/hybrid_solver.hpp"
#if ARMPLAN_WITH_CERES
#include "solvers/ceres/ceres_solver.hpp"
#endif
#if ARMPLAN_WITH_IPOPT
#include "solvers/ipopt/ipopt_solver.hpp"
#endif
#if ARMPLAN_WITH_NLOPT
#include "solvers/nlopt/nlopt_solver.hpp"
#endif
#if ARMPLAN_WITH_PAGMO
#include "solvers/pagmo/pagmo_solver.hpp"
#endif

namespace armplan {

namespace {

Registry& registry() {
  // Built once, on first use; never destroyed (a solver registered by a
  // program may hold objects that must not outlive their own runtime).
  static Registry* const r = [] {
    auto* reg = new Registry;
    register_ga(*reg);
    register_random_search(*reg);
#if ARMPLAN_WITH_IPOPT
    register_ipopt(*reg);
#endif
#if ARMPLAN_WITH_NLOPT
    register_nlopt(*reg);
#endif
#if ARMPLAN_WITH_CERES
    register_ceres(*reg);
#endif
#if ARMPLAN_WITH_PAGMO
    register_pagmo(*reg);
#endif
#if ARMPLAN_WITH_NLOPT && ARMPLAN_WITH_IPOPT
    // The hybrid's solvers, built here where they are registered.
    HybridSolvers hs;
    hs.ga = [reg] { return reg->create("ga"); };
    hs.local = [reg] { return reg->create("nlopt:LD_SLSQP"); };
    hs.polish = [reg] { return reg->create("ipopt"); };
#if ARMPLAN_WITH_PAGMO
    hs.de = [reg] { return reg->create("pagmo:de"); };
    hs.cmaes = [reg] { return reg->create("pagmo:cmaes"); };
#endif
    register_hybrid(*reg, std::move(hs));
#endif
    return reg;
  }();
  return *r;
}

}  // namespace

const Registry& default_registry() { return registry(); }

void register_solver(const std::string& key, const std::string& description,
                     Registry::Factory factory, std::vector<std::string> names, bool replace) {
  if (names.empty()) names = {key};
  registry().add(key, description, std::move(names), std::move(factory), replace);
}

#if !ARMPLAN_WITH_PAGMO
std::vector<std::vector<double>> evolve_two_objectives(
    const std::string& algorithm, const std::vector<double>&, const std::vector<double>&,
    const std::function<std::array<double, 2>(const double*)>&, long, int, std::uint64_t) {
  throw InputError("multi-objective '" + algorithm + "': this armplan was built without pagmo");
}
#endif

std::vector<std::string> built_backends() {
  std::vector<std::string> out;
#if ARMPLAN_WITH_NLOPT
  out.push_back("nlopt");
#endif
#if ARMPLAN_WITH_IPOPT
  out.push_back("ipopt");
#endif
#if ARMPLAN_WITH_CERES
  out.push_back("ceres");
#endif
#if ARMPLAN_WITH_PAGMO
  out.push_back("pagmo");
#endif
  return out;
}

}  // namespace armplan
