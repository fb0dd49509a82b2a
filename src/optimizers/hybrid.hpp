// "hybrid": the flagship hybrid of a global search and local refinement, made
// to find the best basin on every seed rather than the GA's nearest one:
//  0. pagmo's DE (best/1/bin, F 0.8, CR 0.7, population 15) on a share of the
//     budget (collapse_share, 0.08) on the subspace the problem suggests,
//     Problem::collapsed_start (for the trajectory problem the first segment
//     collapsed: the first via posture pinned at the start posture, t_1 at
//     its lower bound; the view is PinnedGenes): the best known answers of
//     most obstacle instances lie next to it and the stages below rarely
//     land there (benchmarks/README.md); it runs twice, each run with a seed and
//     a share of its own, the second paid by the GA (collapse_min_runs, 2;
//     more, up to collapse_runs, only while no run's best is feasible);
//     their best is a member of the GA's first population, and their bests
//     are the first points step 2 refines (collapse_polish);
//  1. the paper's GA on a share of the budget (global_share, 0.3), then
//     pagmo's CMA-ES on another (cmaes_share, 0.2) from its own random
//     population, restarted with a doubled population whenever it stops
//     while ten generations still fit (IPOP-CMA-ES): a second global search
//     of another kind, which reaches basins the GA's crossover does not;
//  2. a cheap local method (NLopt's SLSQP on the smooth form) from each
//     CMA-ES run's champion (best first), then from each of the GA
//     archive's first `starts` distinct candidates (their niches); a start
//     over a torque limit on the dense grid is first slowed by the
//     smallest factor up to max_retime that keeps the limits
//     (retime_starts: Problem::within_limits, one call for its fitness),
//     an answer itself and SLSQP's start (from the point itself SLSQP can
//     leave the basin);
//  3. monotonic basin hopping (cf. pagmo::mbh) from the best point so far:
//     redraw `reset_genes` (3) genes, chosen at random, uniformly in their
//     ranges and keep the others (reset_hop: the GA's mutation on 3
//     genes; the better basins the near hops missed differ from the
//     reached ones in a few genes by much of their ranges, benchmarks/README.md;
//     with reset_genes=0 instead every gene perturbed within +-perturbation
//     of its range, or, if far_perturbation > 0, +-far_perturbation after
//     far_after rejected hops in a row: HopSchedule), refine locally, keep the result if it is
//     better (verified first, then paper fitness), until the budget less
//     the last stage's share is used;
//  4. Ipopt polishes the best point with what is left (polish_share) but
//     the last exact_share, with the exchange method's exact rounds
//     (RunOptions::exact_limits: the limits themselves between the samples,
//     not only within the dense check's tolerance; the SLSQP runs before
//     screen without them);
//  5. if its answer still exceeds a limit (its rounds did not fit), SLSQP's
//     exact rounds from the best with the rest;
//  5b. with exact limits, if an answer of any earlier stage keeps every
//     limit on the dense grid (within_limits at factor 1) at a lower
//     fitness than the polished one, it is the answer (keep_within);
//  6. if the answer is still over a torque limit on the dense grid (by less
//     than the check's tolerance), the same path slowed by the smallest
//     factor up to max_retime (1.01) that keeps the limits
//     (Problem::within_limits, dynamic time scaling; no problem call);
//  7. if no slowing keeps it (gravity holds the peak, so the dynamic part a
//     slower traversal scales down is not what exceeds the limit), SLSQP's
//     exact rounds once more from it with what budget is left, on the view
//     whose torque limits are tightened just beyond the rounds' precision
//     (Problem::tightened: 3e-5), taken if that answer is verified and
//     keeps the limits (`tighten`, default 1; 0: off);
//  8. if the answer still exceeds a torque limit on the dense grid (step 7
//     did not keep it, or had no budget left), the best verified answer of
//     any stage that keeps every limit is the run's if its fitness is at
//     most `fallback_within` (0.01: 1%) higher; 0: never.
// Every local run is a counted run on the same problem, with the exchange
// method for the semi-infinite constraints (Optimizer::minimize); with
// share_rows (default 1) on a view with every exchange row the runs before
// it added (Problem::with_rows_of of their Result::view). The
// answer is the exact rounds' if they converged on a verified point (at a
// fitness a little above the point before, which exceeded a limit within
// the tolerance) unless step 5b finds a better one within the limits, else
// the best point of all stages (verified first, then paper fitness), and
// an answer over a limit gives way to one within them (step 8). Measured against polishing more
// GA niches with Ipopt alone and against ga>ipopt: benchmarks/README.md.
#pragma once

#include <vector>

#include "armplan/optimizers/registry.hpp"
#include "util/rng.hpp"

namespace armplan {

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

// Registers "hybrid" on `registry`, whose "ga", "nlopt:LD_SLSQP" and
// "ipopt" entries it runs (register those first).
void register_hybrid(Registry& registry);

}  // namespace armplan
