// The hybrid's stages (armplan/optimizers/hybrid.hpp): one function each,
// on the run's shared state, each returning the record of what it did.
#include "optimizers/hybrid_solver.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "armplan/core/capabilities.hpp"
#include "core/pinned_genes.hpp"
#include "util/clock.hpp"
#include "util/rng.hpp"

namespace armplan {
namespace {

// The cost cap (cost_cap): the SLSQP runs of niches and hops stop where the
// run's nominal cost in fitness calls (fitness and smooth-value calls 1
// each, a derivative call derivative_base + derivative_per_gene x genes),
// with the polish's share at its estimated cost, would exceed cost_cap
// times the budget. `end` is the budget until the cap stops them, then the
// calls so far, those of the last run it allowed and the polish's share.
class CostCap {
 public:
  CostCap(const HybridOptions& o, long budget, int dim)
      : reserve_(static_cast<long>(o.polish_share * budget)),
        cap_(o.cost_cap * static_cast<double>(budget)),
        derivative_cost_(o.derivative_base + o.derivative_per_gene * dim),
        // The polish's calls at the mean of a value call's and a derivative
        // call's (Ipopt's polish makes mostly value calls, its line search's;
        // SLSQP's exact rounds about as many of each).
        reserve_cost_(static_cast<double>(reserve_) * (1 + derivative_cost_) / 2),
        end_(budget) {}

  long reserve() const { return reserve_; }
  long left(const RunContext& ctx) const { return end_ - ctx.used(); }
  bool capped() const { return capped_; }
  long capped_at() const { return capped_at_; }

  // The calls an SLSQP run of niches and hops may make (at most `want`):
  // those the budget leaves beside the reserve, and within the cap those
  // whose cost at the derivative's (the dearest kind) keeps the cost so far,
  // theirs and the reserve's under it. Where the cap is what limits them,
  // the run is capped from then on.
  long allowed(const RunContext& ctx, long want) {
    const long by_budget = std::min(want, left(ctx) - reserve_);
    if (cap_ <= 0 || capped_) return by_budget;  // once capped, `end_` holds the cap
    const CallCounts c = ctx.calls();
    const double spent = static_cast<double>(c.fitness + c.penalized + c.smooth_value) +
                         derivative_cost_ * static_cast<double>(c.smooth_derivatives);
    const double room = (cap_ - spent - reserve_cost_) / derivative_cost_;
    const long by_cap = room > 0 ? static_cast<long>(room) : 0;
    if (by_cap >= by_budget) return by_budget;
    capped_ = true;
    capped_at_ = ctx.used();
    end_ = capped_at_ + by_cap + reserve_;
    return by_cap;
  }

 private:
  long reserve_;
  double cap_, derivative_cost_, reserve_cost_;
  long end_;
  bool capped_ = false;
  long capped_at_ = 0;
};

// The state the stages share.
struct State {
  State(const Problem& p, const RunContext& c, const HybridOptions& opts, const HybridSolvers& s)
      : problem(p), ctx(c), o(opts), solvers(s), dim(p.dimension()),
        max_alpha(std::max(1.0, opts.max_retime)),
        keep_within(c.exact_limits && opts.keep_within),
        fallback_within(c.exact_limits && opts.fallback_within > 0),
        cap(opts, c.budget, p.dimension()), local(s.local()),
        semi(capability<SemiInfinite>(p)), retimable(capability<Retimable>(p)),
        collapsible(capability<Collapsible>(p)) {}

  const Problem& problem;
  const RunContext& ctx;
  const HybridOptions& o;
  const HybridSolvers& solvers;
  const int dim;
  const double max_alpha;
  // With exact limits: keep the best answer of any stage that keeps the
  // limits themselves on the dense grid (within_limits at alpha 1), for
  // keep_within and fallback.
  const bool keep_within, fallback_within;
  CostCap cap;
  const std::unique_ptr<Optimizer> local;  // SLSQP
  // The problem's capabilities (null: it has none; each stage that needs
  // one then does nothing).
  const SemiInfinite* const semi;
  const Retimable* const retimable;
  const Collapsible* const collapsible;
  Outcome out;
  HybridRecord rec;
  std::vector<double> best;
  double best_f = INFINITY;
  std::vector<double> kept;
  double kept_f = INFINITY;
  // The exchange rows found so far (share_rows): the local runs are made on
  // this view of the problem, so a run starts with the points between the
  // samples where earlier runs' optima broke a limit.
  std::shared_ptr<const Problem> rows;
  std::uint64_t stream = 1;  // the next local run's k (SeedStream::local)

  long left() const { return cap.left(ctx); }
  Retimable::Retimed within_limits(const std::vector<double>& x, double max_alpha) const {
    return retimable ? retimable->within_limits(x.data(), max_alpha) : Retimable::Retimed{};
  }
  const Problem& on() const { return rows ? *rows : problem; }
  std::uint64_t local_seed() { return derive_seed(ctx.seed, SeedStream::local, stream++); }

  // A stage's answer: kept (within the limits) and the best (verified
  // first, then paper fitness); whether it is the new best.
  bool consider(const Result& r) {
    if ((keep_within || fallback_within) && r.f < kept_f && static_cast<int>(r.x.size()) == dim &&
        !within_limits(r.x, 1.0).x.empty()) {
      kept = r.x;
      kept_f = r.f;
    }
    if (best.empty() || pick_best(problem, {{&best, best_f}, {&r.x, r.f}}) == 1) {
      best = r.x;
      best_f = r.f;
      return true;
    }
    return false;
  }
  // After each local run (and its consider): the rows of the views so far
  // that are near their limits at the best point or at the run's answer
  // (the rest dropped: each point costs as much as a sample in every call).
  void keep_rows(Result& r) {
    if (o.share_rows) {
      std::vector<const Problem*> from;
      if (rows) from.push_back(rows.get());
      if (r.view) from.push_back(r.view.get());
      if (!from.empty() && semi)
        rows = semi->with_rows_of(from, {best.data(), r.x.data()}, o.row_within);
    }
    r.view.reset();  // it refers to `rows` as it was
  }
  RunOptions options(const std::vector<double>* x0, long calls, std::uint64_t seed,
                     bool exact_limits = false) const {
    RunOptions ro;
    ro.exact_limits = exact_limits;
    ro.history = false;  // the hybrid's own log keeps the history
    if (x0) ro.x0 = *x0;
    ro.budget = std::max(1L, calls);
    ro.seed = seed;
    ro.threads = ctx.threads;
    return ro;
  }
  void push(Result r, const std::string& solver) {
    r.solver = solver;
    out.stages.push_back(std::move(r));
  }
};

// Times a stage and counts its calls: from the run's log, unless the
// stage counts them itself (count()).
class StageScope {
 public:
  StageScope(const State& s, HybridStage stage) : s_(s), used0_(s.ctx.used()), t0_(wall_seconds()) {
    rec_.stage = stage;
  }
  StageRecord& record() { return rec_; }
  // The calls by the stage's runs' own counts (collapse, ga).
  void count(long calls) { own_calls_ = calls; }
  StageRecord done(StageStop stopped = StageStop::done) {
    rec_.calls = own_calls_ >= 0 ? own_calls_ : s_.ctx.used() - used0_;
    rec_.wall_time_s = wall_seconds() - t0_;
    rec_.stopped = stopped;
    return rec_;
  }

 private:
  const State& s_;
  long used0_;
  double t0_;
  long own_calls_ = -1;
  StageRecord rec_;
};

// collapse: a global search of the subspace the problem suggests
// (Collapsible::collapsed_start), whose answers (mapped back to whole points)
// seed the GA's first population and are the first starts SLSQP refines;
// its calls come out of the whole budget, a second run's paid by the GA.
// Returns its answers, best first (none when it did not run).
std::vector<std::vector<double>> collapse_stage(State& s, long& used) {
  std::vector<std::vector<double>> answers;
  const HybridOptions& o = s.o;
  const long share = static_cast<long>(o.collapse_share * s.ctx.budget);
  const std::vector<Collapsible::Pin> pins =
      s.collapsible ? s.collapsible->collapsed_start() : std::vector<Collapsible::Pin>{};
  if (share < 2 * o.collapse_population || pins.empty() || static_cast<int>(pins.size()) >= s.dim)
    return answers;
  StageScope scope(s, HybridStage::collapse);
  const PinnedGenes sub(s.problem, pins);
  double sub_best = INFINITY;
  long sub_calls = 0;
  std::vector<std::pair<double, std::vector<double>>> found;
  for (long k = 0; k < o.collapse_runs && (k < o.collapse_min_runs || !std::isfinite(sub_best)); ++k) {
    std::unique_ptr<Optimizer> de = s.solvers.de();
    de->configure({{"population", std::to_string(o.collapse_population)},
                   {"variant", std::to_string(o.collapse_variant)},
                   {"F", std::to_string(o.collapse_F)},
                   {"CR", std::to_string(o.collapse_CR)}});
    Result c = de->minimize(
        sub, s.options(nullptr, share, derive_seed(s.ctx.seed, SeedStream::collapse, k + 1)));
    sub_calls += c.evaluations.fitness;
    if (static_cast<int>(c.x.size()) == sub.dimension()) {
      c.x = sub.full(c.x);
      s.consider(c);
      sub_best = std::min(sub_best, c.f);
      found.emplace_back(c.f, c.x);
    }
    ++scope.record().runs;
    s.push(std::move(c), "pagmo:de (collapsed first segment)");
  }
  used = sub_calls;
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& f : found) answers.push_back(std::move(f.second));
  s.rec.collapse_genes = sub.dimension();
  s.rec.collapse_answers = static_cast<long>(found.size());
  scope.count(sub_calls);
  scope.record().best = sub_best;
  s.rec.stages.push_back(scope.done());
  return answers;
}

// ga: the paper's GA on its share (less what a second collapse run took
// beyond the collapse's share), from `seeded` if given. Returns the GA
// archive's first `starts` distinct candidates.
std::vector<std::vector<double>> ga_stage(State& s, const std::optional<std::vector<double>>& seeded,
                                          long collapse_used) {
  StageScope scope(s, HybridStage::ga);
  const long collapse_share = static_cast<long>(s.o.collapse_share * s.ctx.budget);
  const long share = std::max(1L, static_cast<long>(s.o.global_share * s.ctx.budget) -
                                      std::max(0L, collapse_used - collapse_share));
  Result g = s.solvers.ga()->minimize(s.problem,
                                      s.options(seeded ? &*seeded : nullptr, share, s.ctx.seed));
  s.consider(g);
  std::vector<std::vector<double>> starts = g.candidates;
  if (starts.empty()) starts.push_back(g.x);
  starts.resize(std::min<size_t>(starts.size(), s.o.starts));
  scope.record().runs = 1;
  scope.count(g.evaluations.fitness);
  scope.record().best = g.f;
  s.push(std::move(g), "ga");
  s.rec.stages.push_back(scope.done(StageStop::budget));
  return starts;
}

// cmaes: a second global search of another kind from its own populations,
// restarted with a doubled population each time it stops before its share
// is used (IPOP-CMA-ES, Auger and Hansen 2005). Returns the restarts'
// champions, best first (other basins than the GA's niches).
std::vector<std::vector<double>> cmaes_stage(State& s) {
  std::vector<std::vector<double>> out;
  const long share = std::min(static_cast<long>(s.o.cmaes_share * s.ctx.budget),
                              s.left() - s.cap.reserve());
  if (share <= 0) return out;
  StageScope scope(s, HybridStage::cmaes);
  const long start_calls = s.ctx.used();
  std::vector<std::pair<double, std::vector<double>>> champions;
  long population = s.o.cmaes_population;
  long restarts = 0;
  while (share - (s.ctx.used() - start_calls) >= 10 * population) {
    std::unique_ptr<Optimizer> cmaes = s.solvers.cmaes();
    cmaes->configure({{"population", std::to_string(population)}});
    Result c = cmaes->minimize(
        s.problem, s.options(nullptr, share - (s.ctx.used() - start_calls),
                             derive_seed(s.ctx.seed, SeedStream::cmaes, restarts + 1)));
    s.consider(c);
    champions.emplace_back(c.f, c.x);
    ++restarts;
    population *= 2;
    s.push(std::move(c), "pagmo:cmaes");
  }
  std::stable_sort(champions.begin(), champions.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& c : champions) out.push_back(std::move(c.second));
  scope.record().runs = restarts;
  scope.record().best = champions.empty() ? INFINITY : champions.front().first;
  s.rec.stages.push_back(scope.done(StageStop::budget));
  return out;
}

// niches: SLSQP from each start. A start over a torque limit on the dense
// grid is traversed slower first, if that keeps the limits (retime_starts):
// that point is an answer itself, and SLSQP starts from it inside the limits
// (from the point itself it can leave the basin: obstacles/k3/2 seed 6, a
// collapse answer 2.2e-3 over a limit at 34.523, went to 35.126; slowed
// 1.002 times, 34.526 within the limits).
void niches_stage(State& s, const std::vector<std::vector<double>>& starts) {
  StageScope scope(s, HybridStage::niches);
  StageStop stopped = StageStop::done;
  for (std::vector<double> x0 : starts) {
    if (s.cap.allowed(s.ctx, s.o.local_budget) < 1) {
      stopped = s.cap.capped() ? StageStop::cost_cap : StageStop::budget;
      break;
    }
    if (s.o.retime_starts && static_cast<int>(x0.size()) == s.dim && s.left() - s.cap.reserve() >= 2) {
      const Retimable::Retimed w = s.within_limits(x0, s.max_alpha);
      if (!w.x.empty() && w.alpha > 1) {
        Result t;
        t.x = w.x;
        t.f = s.problem.fitness(t.x.data());
        s.consider(t);
        x0 = w.x;
        ++s.rec.slowed_starts;
      }
    }
    Result r = s.local->minimize(
        s.on(), s.options(&x0, s.cap.allowed(s.ctx, s.o.local_budget), s.local_seed()));
    ++scope.record().runs;
    s.consider(r);
    s.keep_rows(r);
    s.out.candidates.push_back(r.x);
  }
  scope.record().best = s.best_f;
  s.rec.stages.push_back(scope.done(stopped));
}

// hops: monotonic basin hopping from the best: a reset hop of reset_genes
// genes (or, with reset_genes 0, every gene perturbed by the HopSchedule's
// step), refined by SLSQP, kept if better, while a run of at least
// min(local_budget, 50) calls fits.
void hops_stage(State& s) {
  StageScope scope(s, HybridStage::hops);
  Rng rng(derive_seed(s.ctx.seed, SeedStream::hops, 0));
  HopSchedule schedule(s.o.perturbation, s.o.far_perturbation, s.o.far_after);
  s.rec.reset_genes = s.o.reset_genes;
  for (long calls; (calls = s.cap.allowed(s.ctx, s.o.local_budget)) >= std::min(s.o.local_budget, 50L);) {
    std::vector<double> y = s.best;
    if (s.o.reset_genes > 0) {
      y = reset_hop(std::move(y), s.problem.lower(), s.problem.upper(), s.o.reset_genes, rng);
    } else {
      const double step = schedule.step();
      s.rec.far_hops += schedule.far_next();
      for (int i = 0; i < s.dim; ++i) {
        const double lo = s.problem.lower()[i], hi = s.problem.upper()[i];
        y[i] = std::clamp(y[i] + step * (hi - lo) * rng.uniform(-1.0, 1.0), lo, hi);
      }
    }
    Result r = s.local->minimize(s.on(), s.options(&y, calls, s.local_seed()));
    ++scope.record().runs;
    const bool better = s.consider(r);
    s.rec.accepted_hops += better;
    schedule.record(better);
    s.keep_rows(r);
  }
  if (s.cap.capped()) s.rec.capped_at = s.cap.capped_at();
  scope.record().best = s.best_f;
  s.rec.stages.push_back(scope.done(s.cap.capped() ? StageStop::cost_cap : StageStop::budget));
}

// A converged exact round's verified answer is the run's even at a higher
// fitness than the point before, which exceeded a limit.
void take_exact(State& s, const Result& r) {
  if (r.status == Status::converged && std::isfinite(r.f) && s.problem.acceptable(r.x.data())) {
    s.best = r.x;
    s.best_f = r.f;
  } else {
    s.consider(r);
  }
}

// polish: Ipopt from the best, with the exchange method's exact rounds (the
// limits themselves between the samples), all but the last exact_share;
// exact: if its answer still exceeds a limit within the dense check's
// tolerance (its rounds did not fit: Ipopt's L-BFGS starts again each
// round), SLSQP's exact rounds from the best with the rest.
void polish_stages(State& s) {
  const long exact_reserve = s.ctx.exact_limits ? static_cast<long>(s.o.exact_share * s.ctx.budget) : 0;
  s.out.status = Status::budget_exhausted;
  if (s.left() - exact_reserve >= 1) {
    StageScope scope(s, HybridStage::polish);
    Result r = s.solvers.polish()->minimize(
        s.on(), s.options(&s.best, s.left() - exact_reserve, s.local_seed(), s.ctx.exact_limits));
    take_exact(s, r);
    s.keep_rows(r);
    s.out.status = r.status;
    s.rec.polish_message = r.message;
    scope.record().runs = 1;
    scope.record().best = s.best_f;
    s.push(std::move(r), "ipopt");
    s.rec.stages.push_back(scope.done());
  }
  if (s.ctx.exact_limits && s.left() >= 1 && s.semi && s.semi->exchange(s.best.data(), true)) {
    StageScope scope(s, HybridStage::exact);
    Result r = s.local->minimize(s.on(), s.options(&s.best, s.left(), s.local_seed(), true));
    take_exact(s, r);
    s.keep_rows(r);
    if (r.status == Status::converged) s.out.status = r.status;
    s.rec.exact_message = r.message;
    scope.record().runs = 1;
    scope.record().best = s.best_f;
    s.push(std::move(r), "nlopt:LD_SLSQP");
    s.rec.stages.push_back(scope.done());
  }
}

// keep_within: the exact rounds from the best may end in a worse basin than
// an earlier answer within the limits (obstacles/k3/3 seed 6: 35.47 from a
// point 6.5e-4 over a torque limit, while the collapse had found 34.53
// within them); then that answer is the run's.
void keep_within_stage(State& s) {
  if (!s.keep_within || s.kept.empty() || !(s.kept_f < s.best_f)) return;
  StageScope scope(s, HybridStage::keep_within);
  s.rec.kept_f = s.kept_f;
  s.rec.replaced_f = s.best_f;
  s.best = s.kept;
  s.best_f = s.kept_f;
  scope.record().best = s.best_f;
  s.rec.stages.push_back(scope.done());
}

// retime: the same path slower, just enough to keep the torque limits on
// the dense grid where the exact rounds left it over them by less than the
// check's tolerance (uncounted dense scans, no problem call). With
// max_retime 1 it only says whether the answer keeps the limits. Returns
// the slowed answer (empty: no slowing up to max_retime keeps the limits).
Retimable::Retimed retime_stage(State& s) {
  if (!s.ctx.exact_limits) return {};
  StageScope scope(s, HybridStage::retime);
  const Retimable::Retimed slowed = s.within_limits(s.best, s.max_alpha);
  s.rec.max_retime = s.max_alpha;
  if (s.max_alpha > 1) {
    if (slowed.x.empty()) {
      s.rec.retime_impossible = true;
    } else if (slowed.alpha > 1) {
      s.best = slowed.x;
      s.rec.retime_alpha = slowed.alpha;
    }
  }
  scope.record().best = s.best_f;
  s.rec.stages.push_back(scope.done(slowed.x.empty() ? StageStop::declined : StageStop::done));
  return slowed;
}

// tighten: where the answer is verified but over a torque limit that no
// slowing brings it under (gravity holds the peak, so the dynamic part that
// a slower traversal scales down is not what exceeds it), SLSQP's exact
// rounds once more from it, on the view whose limits are tightened just
// beyond the rounds' precision (SemiInfinite::tightened; the trajectory problem:
// by 3e-5). Taken if that answer is verified and keeps the limits (itself,
// or slowed by within_limits). Returns whether the answer keeps them now.
bool tighten_stage(State& s) {
  if (!(s.o.tighten && s.left() >= 1 && s.problem.acceptable(s.best.data()))) return false;
  const SemiInfinite* on_semi = capability<SemiInfinite>(s.on());
  const std::unique_ptr<Problem> tight = on_semi ? on_semi->tightened() : nullptr;
  if (!tight) return false;
  StageScope scope(s, HybridStage::tighten);
  Result r = s.local->minimize(*tight, s.options(&s.best, s.left(), s.local_seed(), true));
  r.view.reset();  // a view of `tight`
  const Retimable::Retimed k = std::isfinite(r.f) && s.problem.acceptable(r.x.data())
                                   ? s.within_limits(r.x, s.max_alpha)
                                   : Retimable::Retimed{};
  s.rec.tighten_message = r.message;
  if (!k.x.empty()) {
    s.best = k.x;
    s.best_f = r.f;
    s.rec.tighten_alpha = k.alpha;
  }
  scope.record().runs = 1;
  scope.record().best = s.best_f;
  s.push(std::move(r), "nlopt:LD_SLSQP");
  s.rec.stages.push_back(scope.done(k.x.empty() ? StageStop::declined : StageStop::done));
  return !k.x.empty();
}

// fallback: where the answer still exceeds a limit (by less than the
// check's tolerance), the best answer of any stage that keeps every limit on
// the dense grid is the run's if it costs at most fallback_within more
// fitness (payload/x2/3 seed 4: SLSQP's exact rounds used the budget up at
// a peak of 1.0006; the answer within the limits 0.34% higher). One that
// costs more is not taken: a far worse basin is not what a limit exceeded by
// less than the tolerance is worth by default (an answer that is not
// verified gives way whatever the cost).
void fallback_stage(State& s) {
  if (s.kept.empty() || !s.problem.acceptable(s.kept.data())) return;
  StageScope scope(s, HybridStage::fallback);
  const bool take =
      s.kept_f <= s.best_f * (1 + s.o.fallback_within) || !s.problem.acceptable(s.best.data());
  s.rec.kept_f = s.kept_f;
  s.rec.fallback_answer_f = s.best_f;
  s.rec.fallback_most = s.o.fallback_within;
  if (take) {
    s.best = s.kept;
    s.best_f = s.kept_f;
  }
  scope.record().best = s.best_f;
  s.rec.stages.push_back(scope.done(take ? StageStop::done : StageStop::declined));
}

class Hybrid final : public Optimizer {
 public:
  explicit Hybrid(HybridSolvers solvers) : solvers_(std::move(solvers)) {}
  std::string name() const override { return "hybrid"; }
  long default_budget(const Problem&) const override { return 19000; }
  ThreadSafety thread_safety() const override { return ThreadSafety::none; }  // Ipopt
  std::vector<ParamSpec> parameters() const override { return HybridOptions::parameters(); }

  // The defaults too, before any run (a build without pagmo).
  void check_problem(const Problem&) const override { check(params()); }

 protected:
  void check(const Params& p) const override {
    const HybridOptions o = HybridOptions::from(p);
    if (o.cmaes_share > 0 && !solvers_.cmaes)
      throw InputError("solver 'hybrid': cmaes_share " + std::to_string(o.cmaes_share) +
                       " needs pagmo:cmaes, which this build lacks (set cmaes_share=0)");
    if (o.collapse_share > 0 && !solvers_.de)
      throw InputError("solver 'hybrid': collapse_share " + std::to_string(o.collapse_share) +
                       " needs pagmo:de, which this build lacks (set collapse_share=0)");
    std::string error;
    if (!o.is_valid(&error)) throw InputError("solver 'hybrid': " + error);
  }

  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    const Params p = params();
    check(p);
    const HybridOptions o = HybridOptions::from(p);
    State s(problem, ctx, o, solvers_);
    long collapse_used = 0;
    const std::vector<std::vector<double>> collapsed = collapse_stage(s, collapse_used);
    std::optional<std::vector<double>> seeded = ctx.x0;
    if (!collapsed.empty() && !seeded) seeded = collapsed.front();
    std::vector<std::vector<double>> starts = ga_stage(s, seeded, collapse_used);
    const std::vector<std::vector<double>> champions = cmaes_stage(s);
    starts.insert(starts.begin(), champions.begin(), champions.end());
    if (o.collapse_polish) starts.insert(starts.begin(), collapsed.begin(), collapsed.end());
    niches_stage(s, starts);
    hops_stage(s);
    polish_stages(s);
    keep_within_stage(s);
    const Retimable::Retimed slowed = retime_stage(s);
    bool keeps_limits = !slowed.x.empty();
    if (ctx.exact_limits && slowed.x.empty()) keeps_limits = tighten_stage(s);
    if (s.fallback_within && !keeps_limits) fallback_stage(s);
    if (o.share_rows)
      s.rec.shared_rows = s.rows ? s.rows->num_constraints() - problem.num_constraints() : 0;
    s.out.x = s.best;
    s.out.message = summary(s.rec);
    s.out.report = std::make_shared<HybridRecord>(std::move(s.rec));
    return std::move(s.out);
  }

 private:
  HybridSolvers solvers_;
};

}  // namespace

std::vector<double> reset_hop(std::vector<double> x, const std::vector<double>& lower,
                              const std::vector<double>& upper, long genes, Rng& rng) {
  const long n = static_cast<long>(x.size());
  genes = std::min(genes, n);
  std::vector<long> order(n);
  for (long i = 0; i < n; ++i) order[i] = i;
  for (long k = 0; k < genes; ++k) {  // a partial Fisher-Yates shuffle
    std::swap(order[k], order[k + static_cast<long>(rng.below(n - k))]);
    x[order[k]] = rng.uniform(lower[order[k]], upper[order[k]]);
  }
  return x;
}

void register_hybrid(Registry& registry, HybridSolvers solvers) {
  registry.add("hybrid",
               "the flagship hybrid: the GA and CMA-ES, SLSQP from their champions and the GA "
               "archive's niches, monotonic basin hopping with SLSQP, Ipopt's polish "
               "(armplan/optimizers/hybrid.hpp)",
               {"hybrid"}, [solvers](const std::string&) { return std::make_unique<Hybrid>(solvers); });
}

}  // namespace armplan
