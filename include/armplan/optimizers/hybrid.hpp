// "hybrid": the flagship hybrid of global searches and local refinement,
// made to find the best basin on every seed rather than the GA's nearest
// one. Its stages, each a function of its own with a record of what it did
// (docs/hybrid.md has the table of stages and parameters):
//
//   collapse     pagmo's DE on the subspace the problem suggests
//                (Collapsible::collapsed_start: the first segment collapsed)
//   ga           the paper's GA, seeded with the collapse's best
//   cmaes        pagmo's IPOP-CMA-ES from its own random populations
//   niches       SLSQP from the CMA-ES champions, then the GA archive's niches,
//                each start over a torque limit slowed into them first
//   hops         monotonic basin hopping from the best, refined by SLSQP
//   polish       Ipopt from the best, with the exchange method's exact rounds
//   exact        SLSQP's exact rounds, where Ipopt's left a limit exceeded
//   keep_within  an earlier answer within the limits, if it is better
//   retime       the same path slowed into the torque limits
//   tighten      SLSQP's exact rounds on the tightened view, where no slowing helps
//   fallback     the best answer within the limits, if at most 1% higher
//
// Every sub-run is a counted run on the same problem (Optimizer::minimize);
// the SLSQP runs and the polish share the exchange rows the runs before them
// added (share_rows), and a nominal cost cap stops the SLSQP runs
// (cost_cap). Result::report is a HybridRecord; Result::message is rendered
// from it (summary).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "armplan/optimizers/optimizer.hpp"
#include "armplan/optimizers/params.hpp"

namespace armplan {

// The hybrid's settings, typed: its declared parameters (`armplan list`,
// configure(KEY=VALUE)) read once and validated once. The defaults are the
// parameters' defaults.
struct HybridOptions {
  // collapse: pagmo's DE on the collapsed first segment
  double collapse_share = 0.08, collapse_F = 0.8, collapse_CR = 0.7;
  long collapse_population = 15, collapse_variant = 6, collapse_runs = 2, collapse_min_runs = 2;
  bool collapse_polish = true;
  // ga, cmaes: the global searches' shares
  double global_share = 0.3, cmaes_share = 0.2;
  long cmaes_population = 20;
  // niches, hops: the SLSQP runs
  long starts = 16, local_budget = 400, reset_genes = 3, far_after = 4;
  double perturbation = 0.1, far_perturbation = 0;
  bool retime_starts = true, share_rows = true;
  double row_within = 0.02;
  // the cost cap of the SLSQP runs
  double cost_cap = 1.7, derivative_base = 2, derivative_per_gene = 0.1;
  // polish ... fallback
  double polish_share = 0.1, exact_share = 0.02, fallback_within = 0.01, max_retime = 1.01;
  bool tighten = true, keep_within = true;

  // The declared parameters, with these options as their defaults.
  static std::vector<ParamSpec> parameters();
  // The options of checked parameters (every field within its range).
  static HybridOptions from(const Params& params);
  // Beyond the ranges: collapse_min_runs <= collapse_runs. Fails with a
  // message naming the fields and their values.
  bool is_valid(std::string* error) const;
};

// The seeds of the hybrid's sub-runs: the k-th run (k >= 1) of a stream is
// seeded with the run's seed offset by k times the stream's prime (the GA
// takes the run's own seed); `hops` is the basin hops' generator (k unused).
enum class SeedStream { collapse, cmaes, local, hops };
std::uint64_t derive_seed(std::uint64_t seed, SeedStream stream, std::uint64_t k);

enum class HybridStage {
  collapse, ga, cmaes, niches, hops, polish, exact, keep_within, retime, tighten, fallback
};
const char* to_string(HybridStage stage);

// Why a stage ended.
enum class StageStop {
  done,      // it did what it does
  budget,    // its share of the budget was used
  cost_cap,  // the cost cap stopped it (niches, hops)
  declined,  // it ran, and its answer was not taken (keep_within, tighten, fallback)
};
const char* to_string(StageStop stop);

// What one stage did.
struct StageRecord {
  HybridStage stage = HybridStage::ga;
  long runs = 0;   // sub-runs (minimize calls)
  long calls = 0;  // problem calls: of its runs' own counts for collapse and
                   // ga, of the run's log for the others
  // The best fitness its own runs found (collapse, ga, cmaes; +inf if none)
  // or, for the others, the run's best after it.
  double best = std::numeric_limits<double>::infinity();
  double wall_time_s = 0;
  StageStop stopped = StageStop::done;
};

// What a hybrid run did: its stages in the order they ran (one that did not
// run is absent) and what each found beyond its StageRecord.
struct HybridRecord final : SolverReport {
  std::vector<StageRecord> stages;
  // collapse: the subspace's genes and the runs that gave an answer
  int collapse_genes = 0;
  long collapse_answers = 0;
  // niches: the starts slowed into the torque limits before SLSQP
  long slowed_starts = 0;
  // hops
  long reset_genes = 0;  // redrawn per hop (0: every gene perturbed)
  long accepted_hops = 0;
  long far_hops = 0;
  long capped_at = -1;  // the calls when the cost cap stopped the SLSQP runs; -1: never
  // polish, exact: the solvers' messages
  std::string polish_message, exact_message;
  // keep_within, fallback: the best earlier answer within the limits, and the
  // answer it replaced (keep_within) or was weighed against (fallback)
  double kept_f = std::numeric_limits<double>::infinity();
  double replaced_f = std::numeric_limits<double>::infinity();
  double fallback_answer_f = std::numeric_limits<double>::infinity();
  double fallback_most = 0;  // fallback_within
  // retime: the factor (1: not slowed), or no slowing up to max_retime keeps the limits
  double retime_alpha = 1;
  bool retime_impossible = false;
  double max_retime = 1;
  // tighten: SLSQP's message and the factor its answer was slowed by
  std::string tighten_message;
  double tighten_alpha = 1;
  long shared_rows = -1;  // exchange rows shared between the runs; -1: share_rows off

  // The stage's record; null if it did not run.
  const StageRecord* stage(HybridStage s) const;
};

// The one-paragraph text of a run (Result::message).
std::string summary(const HybridRecord& record);

}  // namespace armplan
