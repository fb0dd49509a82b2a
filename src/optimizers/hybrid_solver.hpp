// The hybrid as a registry entry (armplan/optimizers/hybrid.hpp has its
// options and records), and the basin hops' steps.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "armplan/optimizers/hybrid.hpp"
#include "armplan/optimizers/registry.hpp"
#include "util/rng.hpp"

namespace armplan {

// The solvers the hybrid runs, built by the layer that owns them (the
// solvers' registry): the GA, the local method (SLSQP), the polish (Ipopt),
// and pagmo's DE and CMA-ES (empty when not built: the stages that need
// them refuse to start, naming their share).
struct HybridSolvers {
  using Factory = std::function<std::unique_ptr<Optimizer>()>;
  Factory ga, local, polish, de, cmaes;
};

// Registers "hybrid" on `registry`.
void register_hybrid(Registry& registry, HybridSolvers solvers);

// The basin hops' step (a share of each gene's range): `near` for each hop,
// but `far` for one hop after `far_after` hops in a row were rejected (the
// best has stayed in its basin that long), after which the count starts
// again; far <= 0: always near.
class HopSchedule {
 public:
  HopSchedule(double near, double far, long far_after)
      : near_(near), far_(far), far_after_(far_after) {}
  bool far_next() const { return far_ > 0 && rejected_ >= far_after_; }
  double step() const { return far_next() ? far_ : near_; }
  // After the hop made with step(): whether it was accepted.
  void record(bool accepted) { rejected_ = accepted || far_next() ? 0 : rejected_ + 1; }

 private:
  double near_, far_;
  long far_after_, rejected_ = 0;
};

// A reset hop: `genes` of x's genes (all if more), drawn without
// replacement, each redrawn uniformly in [lower, upper); the others kept.
std::vector<double> reset_hop(std::vector<double> x, const std::vector<double>& lower,
                              const std::vector<double>& upper, long genes, Rng& rng);

}  // namespace armplan
