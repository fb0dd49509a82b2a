// The hybrid's options (its declared parameters, read once) and records,
// and the text rendered from them.
#include "armplan/optimizers/hybrid.hpp"

#include <cstdio>
#include <variant>

namespace armplan {
namespace {

// A parameter and the option it sets: one declaration per name.
using Member = std::variant<double HybridOptions::*, long HybridOptions::*, bool HybridOptions::*>;
struct Field {
  ParamSpec spec;
  Member member;
};

std::vector<Field> fields() {
  const HybridOptions d;
  return {
      {ParamSpec::real("global_share", d.global_share, 0.01, 0.99, "share of the budget for the GA"),
       Member{&HybridOptions::global_share}},
      {ParamSpec::real("cmaes_share", d.cmaes_share, 0, 0.9,
                        "share of the budget for pagmo's CMA-ES after the GA, from its own random "
                        "population, restarted with a doubled one while ten generations fit; "
                        "SLSQP refines its champions first; 0: none"),
       Member{&HybridOptions::cmaes_share}},
      {ParamSpec::real("collapse_share", d.collapse_share, 0, 0.5,
                        "share of the budget for pagmo's DE, before the GA, on the subspace the "
                        "problem suggests (Collapsible::collapsed_start: the first segment collapsed, "
                        "the first via posture at the start's); its best is one of the GA's "
                        "first population; 0: none"),
       Member{&HybridOptions::collapse_share}},
      {ParamSpec::integer("collapse_population", d.collapse_population, 5, 100000,
                           "the population of that search"),
       Member{&HybridOptions::collapse_population}},
      {ParamSpec::integer("collapse_variant", d.collapse_variant, 1, 10, "its pagmo:de variant"),
       Member{&HybridOptions::collapse_variant}},
      {ParamSpec::real("collapse_F", d.collapse_F, 0, 2, "its pagmo:de F"),
       Member{&HybridOptions::collapse_F}},
      {ParamSpec::real("collapse_CR", d.collapse_CR, 0, 1, "its pagmo:de CR"),
       Member{&HybridOptions::collapse_CR}},
      {ParamSpec::integer("collapse_runs", d.collapse_runs, 1, 1000,
                           "runs of that search at most, each with its share and seed; beyond "
                           "collapse_min_runs another only while none has found a feasible "
                           "point"),
       Member{&HybridOptions::collapse_runs}},
      {ParamSpec::integer("collapse_min_runs", d.collapse_min_runs, 1, 1000,
                           "runs of that search at least (at most collapse_runs), each with its "
                           "share and another seed, whether or not one found a feasible point"),
       Member{&HybridOptions::collapse_min_runs}},
      {ParamSpec::integer("collapse_polish", (d.collapse_polish ? 1 : 0), 0, 1,
                           "1: that best is also the first point SLSQP refines (step 2)"),
       Member{&HybridOptions::collapse_polish}},
      {ParamSpec::integer("cmaes_population", d.cmaes_population, 5, 100000,
                           "CMA-ES's first population (doubled at each restart)"),
       Member{&HybridOptions::cmaes_population}},
      {ParamSpec::integer("starts", d.starts, 1, 1000,
                           "GA archive candidates (distinct niches, best first) refined by SLSQP"),
       Member{&HybridOptions::starts}},
      {ParamSpec::integer("local_budget", d.local_budget, 10, 1'000'000, "calls per SLSQP refinement (at most)"),
       Member{&HybridOptions::local_budget}},
      {ParamSpec::integer("reset_genes", d.reset_genes, 0, 1000000,
                           "basin hop: this many genes, drawn at random, redrawn uniformly in "
                           "their ranges, the others kept (the GA's mutation); 0: every gene "
                           "perturbed by `perturbation` instead"),
       Member{&HybridOptions::reset_genes}},
      {ParamSpec::real("perturbation", d.perturbation, 1e-6, 1,
                        "if reset_genes=0, the basin-hopping step: each gene uniform within +- "
                        "this share of its range"),
       Member{&HybridOptions::perturbation}},
      {ParamSpec::real("far_perturbation", d.far_perturbation, 0, 1,
                        "if reset_genes=0, the step of a hop after `far_after` rejected hops in a "
                        "row; 0: none (docs/hybrid.md: 0.5 helped the payload and arms families, "
                        "cost the obstacle ones)"),
       Member{&HybridOptions::far_perturbation}},
      {ParamSpec::integer("far_after", d.far_after, 1, 1000000,
                           "rejected hops in a row before one far hop"),
       Member{&HybridOptions::far_after}},
      {ParamSpec::real("cost_cap", d.cost_cap, 0, 1e6,
                        "2-3. the SLSQP runs stop where the run's nominal cost in fitness calls "
                        "(fitness and smooth-value calls 1 each, a derivative call "
                        "derivative_base + derivative_per_gene x genes) with the polish's share "
                        "(polish_share, each call at the mean of a value and a derivative "
                        "call's) would exceed this many times the budget; the run then ends as "
                        "if its budget were the calls so far and that share. Default: at the "
                        "default 19,000 calls, 32,300, under 2 x the paper GA's "
                        "16,200; 0: no cap"),
       Member{&HybridOptions::cost_cap}},
      {ParamSpec::real("derivative_base", d.derivative_base, 1, 1e6,
                        "a derivative call's nominal cost in fitness calls, its part that does "
                        "not grow with the genes (the value and the scalar chain; at least the "
                        "value's 1)"),
       Member{&HybridOptions::derivative_base}},
      {ParamSpec::real("derivative_per_gene", d.derivative_per_gene, 0, 1e6,
                        "a derivative call's nominal cost in fitness calls, its part per gene "
                        "(one tangent lane)"),
       Member{&HybridOptions::derivative_per_gene}},
      {ParamSpec::real("polish_share", d.polish_share, 0, 0.9,
                        "share of the budget kept for Ipopt's polish and the exact rounds"),
       Member{&HybridOptions::polish_share}},
      {ParamSpec::integer("share_rows", (d.share_rows ? 1 : 0), 0, 1,
                           "1: each SLSQP run and the polish start with the exchange rows the "
                           "runs before them added (0: each from the plain problem)"),
       Member{&HybridOptions::share_rows}},
      {ParamSpec::real("row_within", d.row_within, 0, 1e6,
                        "a shared row is kept while its value (ratio^2 - 1 for torque, 1 - d^2/r^2 "
                        "for clearance) is >= -this at the best point or the last answer"),
       Member{&HybridOptions::row_within}},
      {ParamSpec::real("exact_share", d.exact_share, 0, 0.5,
                        "share of the budget (within polish_share) for SLSQP's exact rounds if "
                        "Ipopt's did not fit"),
       Member{&HybridOptions::exact_share}},
      {ParamSpec::integer("tighten", (d.tighten ? 1 : 0), 0, 1,
                           "7. an answer still over a torque limit (no slowing keeps it) is "
                           "solved once more by SLSQP's exact rounds with the limits tightened "
                           "just beyond the rounds' precision (SemiInfinite::tightened), with what "
                           "budget is left; 0: never"),
       Member{&HybridOptions::tighten}},
      {ParamSpec::integer("retime_starts", (d.retime_starts ? 1 : 0), 0, 1,
                           "2. a start over a torque limit is first traversed slower by the "
                           "smallest factor up to max_retime that keeps the limits "
                           "(Retimable::within_limits; one call for its fitness), an answer "
                           "itself and SLSQP's start; 0: never"),
       Member{&HybridOptions::retime_starts}},
      {ParamSpec::integer("keep_within", (d.keep_within ? 1 : 0), 0, 1,
                           "5b. with exact limits: the best answer of any stage that keeps the "
                           "limits on the dense grid is the run's if the exact rounds end above "
                           "it; 0: never"),
       Member{&HybridOptions::keep_within}},
      {ParamSpec::real("fallback_within", d.fallback_within, 0, 1e6,
                        "8. with exact limits: an answer still over a torque limit on the "
                        "dense grid after steps 6 and 7 gives way to the best answer of any "
                        "stage that keeps the limits if its fitness is at most this share "
                        "higher; 0: never"),
       Member{&HybridOptions::fallback_within}},
      {ParamSpec::real("max_retime", d.max_retime, 1, 2,
                        "6. an answer over a torque limit on the dense grid (within the check's "
                        "tolerance) is traversed slower, by the smallest factor up to this one "
                        "that keeps the limits (Retimable::within_limits); 1: never"),
       Member{&HybridOptions::max_retime}},
  };
}

}  // namespace

std::vector<ParamSpec> HybridOptions::parameters() {
  std::vector<ParamSpec> out;
  for (Field& f : fields()) out.push_back(std::move(f.spec));
  return out;
}

HybridOptions HybridOptions::from(const Params& p) {
  HybridOptions o;
  for (const Field& f : fields()) {
    const std::string& n = f.spec.name;
    if (auto* m = std::get_if<double HybridOptions::*>(&f.member)) o.*(*m) = p.real(n);
    if (auto* m = std::get_if<long HybridOptions::*>(&f.member)) o.*(*m) = p.integer(n);
    if (auto* m = std::get_if<bool HybridOptions::*>(&f.member)) o.*(*m) = p.integer(n) == 1;
  }
  return o;
}

bool HybridOptions::is_valid(std::string* error) const {
  if (collapse_min_runs > collapse_runs) {
    if (error)
      *error = "collapse_min_runs " + std::to_string(collapse_min_runs) + " exceeds collapse_runs " +
               std::to_string(collapse_runs) +
               " (the runs at least against the runs at most: set collapse_min_runs <= "
               "collapse_runs)";
    return false;
  }
  return true;
}

std::uint64_t derive_seed(std::uint64_t seed, SeedStream stream, std::uint64_t k) {
  switch (stream) {
    case SeedStream::collapse: return seed + 15485863ULL * k;
    case SeedStream::cmaes: return seed + 104729ULL * k;
    case SeedStream::local: return seed + 7919ULL * k;
    case SeedStream::hops: return seed * 0x9E3779B97F4A7C15ULL + 17;
  }
  return seed;
}

const char* to_string(HybridStage s) {
  switch (s) {
    case HybridStage::collapse: return "collapse";
    case HybridStage::ga: return "ga";
    case HybridStage::cmaes: return "cmaes";
    case HybridStage::niches: return "niches";
    case HybridStage::hops: return "hops";
    case HybridStage::polish: return "polish";
    case HybridStage::exact: return "exact";
    case HybridStage::keep_within: return "keep_within";
    case HybridStage::retime: return "retime";
    case HybridStage::tighten: return "tighten";
    case HybridStage::fallback: return "fallback";
  }
  return "?";
}

const char* to_string(StageStop s) {
  switch (s) {
    case StageStop::done: return "done";
    case StageStop::budget: return "budget";
    case StageStop::cost_cap: return "cost_cap";
    case StageStop::declined: return "declined";
  }
  return "?";
}

const StageRecord* HybridRecord::stage(HybridStage s) const {
  for (const StageRecord& r : stages)
    if (r.stage == s) return &r;
  return nullptr;
}

namespace {

std::string retimed_text(double alpha) {
  char a[32];
  std::snprintf(a, sizeof a, "%.9f", alpha);
  return std::string("retimed: the same path ") + a +
         " times slower keeps the torque limits on the dense grid";
}

// What the last stages did to the answer: keep_within, retime, tighten,
// fallback.
std::string limits_text(const HybridRecord& r) {
  std::string out;
  if (r.stage(HybridStage::keep_within))
    out += "; an earlier answer within the limits (f " + std::to_string(r.kept_f) +
           ") is better than the polished one (f " + std::to_string(r.replaced_f) + "): taken";
  std::string retimed;
  if (r.retime_impossible)
    retimed = "; not retimed (no slowing up to " + std::to_string(r.max_retime) +
              " keeps the torque limits)";
  else if (r.retime_alpha > 1)
    retimed = "; " + retimed_text(r.retime_alpha);
  if (const StageRecord* t = r.stage(HybridStage::tighten)) {
    if (t->stopped == StageStop::done)
      retimed = "; tightened: SLSQP's exact rounds with tighter torque limits keep "
                "the limits on the dense grid (" + r.tighten_message + ")" +
                (r.tighten_alpha > 1 ? "; " + retimed_text(r.tighten_alpha) : std::string());
    else
      retimed += "; tightened: SLSQP's answer with tighter torque limits does not keep "
                 "the limits either, not taken (" + r.tighten_message + ")";
  }
  if (const StageRecord* f = r.stage(HybridStage::fallback)) {
    const bool take = f->stopped == StageStop::done;
    const double best_f = r.fallback_answer_f, kept_f = r.kept_f;
    char higher[32];
    std::snprintf(higher, sizeof higher, "%.3g%%", 100 * (kept_f / best_f - 1));
    retimed += "; the answer (f " + std::to_string(best_f) +
               ") exceeds a torque limit on the dense grid: the best earlier answer within "
               "the limits (f " + std::to_string(kept_f) + ", " + higher + " higher) " +
               (take ? "taken" : "not taken (fallback_within " + std::to_string(r.fallback_most) + ")");
  }
  return out + retimed;
}

}  // namespace

std::string summary(const HybridRecord& r) {
  std::string out;
  if (const StageRecord* c = r.stage(HybridStage::collapse))
    out += "collapsed first segment (pagmo:de, " + std::to_string(r.collapse_genes) + " genes, " +
           std::to_string(r.collapse_answers) + " runs): " + std::to_string(c->calls) +
           " calls, f " + std::to_string(c->best) + "; ";
  if (const StageRecord* g = r.stage(HybridStage::ga))
    out += "GA " + std::to_string(g->calls) + " calls, f " + std::to_string(g->best);
  if (const StageRecord* c = r.stage(HybridStage::cmaes))
    out += "; CMA-ES " + std::to_string(c->calls) + " calls in " + std::to_string(c->runs) +
           " runs, f " + std::to_string(c->best);
  const StageRecord* niches = r.stage(HybridStage::niches);
  const StageRecord* hops = r.stage(HybridStage::hops);
  out += "; SLSQP from " + std::to_string(niches ? niches->runs : 0) + " starts (" +
         std::to_string(r.slowed_starts) + " slowed into the limits first): f " +
         std::to_string(niches ? niches->best : 0) + "; " + std::to_string(hops ? hops->runs : 0) +
         " basin hops (" +
         (r.reset_genes > 0 ? std::to_string(r.reset_genes) + " genes redrawn each"
                            : std::to_string(r.far_hops) + " far") +
         "), " + std::to_string(r.accepted_hops) + " accepted: f " +
         std::to_string(hops ? hops->best : 0) +
         (r.capped_at >= 0 ? " (stopped by cost_cap after " + std::to_string(r.capped_at) + " calls)"
                           : std::string()) +
         "; ";
  out += r.stage(HybridStage::polish) ? "Ipopt: " + r.polish_message : "no budget left for Ipopt";
  if (r.stage(HybridStage::exact)) out += "; SLSQP for the exact limits: " + r.exact_message;
  out += limits_text(r);
  if (r.shared_rows >= 0)
    out += "; " + std::to_string(r.shared_rows) + " exchange rows shared between the runs";
  return out;
}

}  // namespace armplan
