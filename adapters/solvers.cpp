#include "adapters/solvers.hpp"

#include "ga/ga.hpp"

namespace armplan {

const Registry& default_registry() {
  static const Registry registry = [] {
    Registry r;
    register_ga(r);
    register_random_search(r);
    return r;
  }();
  return registry;
}

}  // namespace armplan
