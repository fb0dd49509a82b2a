#include "optimizers/hybrid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "core/pinned_genes.hpp"
#include "util/rng.hpp"

namespace armplan {
namespace {

class Hybrid final : public Optimizer {
 public:
  explicit Hybrid(const Registry& registry) : registry_(registry) {}
  std::string name() const override { return "hybrid"; }
  long default_budget(const Problem&) const override { return 19000; }
  ThreadSafety thread_safety() const override { return ThreadSafety::none; }  // Ipopt
  std::vector<ParamSpec> parameters() const override {
    return {
        ParamSpec::real("global_share", 0.3, 0.01, 0.99, "share of the budget for the GA"),
        ParamSpec::real("cmaes_share", 0.2, 0, 0.9,
                        "share of the budget for pagmo's CMA-ES after the GA, from its own random "
                        "population, restarted with a doubled one while ten generations fit; "
                        "SLSQP refines its champions first; 0: none"),
        ParamSpec::real("collapse_share", 0.08, 0, 0.5,
                        "share of the budget for pagmo's DE, before the GA, on the subspace the "
                        "problem suggests (Problem::collapsed_start: the first segment collapsed, "
                        "the first via posture at the start's); its best is one of the GA's "
                        "first population; 0: none"),
        ParamSpec::integer("collapse_population", 15, 5, 100000,
                           "the population of that search"),
        ParamSpec::integer("collapse_variant", 6, 1, 10, "its pagmo:de variant"),
        ParamSpec::real("collapse_F", 0.8, 0, 2, "its pagmo:de F"),
        ParamSpec::real("collapse_CR", 0.7, 0, 1, "its pagmo:de CR"),
        ParamSpec::integer("collapse_runs", 2, 1, 1000,
                           "runs of that search at most, each with its share and seed; beyond "
                           "collapse_min_runs another only while none has found a feasible "
                           "point"),
        ParamSpec::integer("collapse_min_runs", 2, 1, 1000,
                           "runs of that search at least (at most collapse_runs), each with its "
                           "share and another seed, whether or not one found a feasible point"),
        ParamSpec::integer("collapse_polish", 1, 0, 1,
                           "1: that best is also the first point SLSQP refines (step 2)"),
        ParamSpec::integer("cmaes_population", 20, 5, 100000,
                           "CMA-ES's first population (doubled at each restart)"),
        ParamSpec::integer("starts", 16, 1, 1000,
                           "GA archive candidates (distinct niches, best first) refined by SLSQP"),
        ParamSpec::integer("local_budget", 400, 10, 1'000'000, "calls per SLSQP refinement (at most)"),
        ParamSpec::integer("reset_genes", 3, 0, 1000000,
                           "basin hop: this many genes, drawn at random, redrawn uniformly in "
                           "their ranges, the others kept (the GA's mutation); 0: every gene "
                           "perturbed by `perturbation` instead"),
        ParamSpec::real("perturbation", 0.1, 1e-6, 1,
                        "if reset_genes=0, the basin-hopping step: each gene uniform within +- "
                        "this share of its range"),
        ParamSpec::real("far_perturbation", 0, 0, 1,
                        "if reset_genes=0, the step of a hop after `far_after` rejected hops in a "
                        "row; 0: none (benchmarks/README.md: 0.5 helped the payload and arms families, "
                        "cost the obstacle ones)"),
        ParamSpec::integer("far_after", 4, 1, 1000000,
                           "rejected hops in a row before one far hop"),
        ParamSpec::real("cost_cap", 1.7, 0, 1e6,
                        "2-3. the SLSQP runs stop where the run's nominal cost in fitness calls "
                        "(fitness and smooth-value calls 1 each, a derivative call "
                        "derivative_base + derivative_per_gene x genes) with the polish's share "
                        "(polish_share, each call at the mean of a value and a derivative "
                        "call's) would exceed this many times the budget; the run then ends as "
                        "if its budget were the calls so far and that share. Default: at the "
                        "default 19,000 calls, 32,300, under issue 14's 2 x the paper GA's "
                        "16,200; 0: no cap"),
        ParamSpec::real("derivative_base", 2, 1, 1e6,
                        "a derivative call's nominal cost in fitness calls, its part that does "
                        "not grow with the genes (the value and the scalar chain; at least the "
                        "value's 1)"),
        ParamSpec::real("derivative_per_gene", 0.1, 0, 1e6,
                        "a derivative call's nominal cost in fitness calls, its part per gene "
                        "(one tangent lane)"),
        ParamSpec::real("polish_share", 0.1, 0, 0.9,
                        "share of the budget kept for Ipopt's polish and the exact rounds"),
        ParamSpec::integer("share_rows", 1, 0, 1,
                           "1: each SLSQP run and the polish start with the exchange rows the "
                           "runs before them added (0: each from the plain problem)"),
        ParamSpec::real("row_within", 0.02, 0, 1e6,
                        "a shared row is kept while its value (ratio^2 - 1 for torque, 1 - d^2/r^2 "
                        "for clearance) is >= -this at the best point or the last answer"),
        ParamSpec::real("exact_share", 0.02, 0, 0.5,
                        "share of the budget (within polish_share) for SLSQP's exact rounds if "
                        "Ipopt's did not fit"),
        ParamSpec::integer("tighten", 1, 0, 1,
                           "7. an answer still over a torque limit (no slowing keeps it) is "
                           "solved once more by SLSQP's exact rounds with the limits tightened "
                           "just beyond the rounds' precision (Problem::tightened), with what "
                           "budget is left; 0: never"),
        ParamSpec::integer("retime_starts", 1, 0, 1,
                           "2. a start over a torque limit is first traversed slower by the "
                           "smallest factor up to max_retime that keeps the limits "
                           "(Problem::within_limits; one call for its fitness), an answer "
                           "itself and SLSQP's start; 0: never"),
        ParamSpec::integer("keep_within", 1, 0, 1,
                           "5b. with exact limits: the best answer of any stage that keeps the "
                           "limits on the dense grid is the run's if the exact rounds end above "
                           "it; 0: never"),
        ParamSpec::real("fallback_within", 0.01, 0, 1e6,
                        "8. with exact limits: an answer still over a torque limit on the "
                        "dense grid after steps 6 and 7 gives way to the best answer of any "
                        "stage that keeps the limits if its fitness is at most this share "
                        "higher; 0: never"),
        ParamSpec::real("max_retime", 1.01, 1, 2,
                        "6. an answer over a torque limit on the dense grid (within the check's "
                        "tolerance) is traversed slower, by the smallest factor up to this one "
                        "that keeps the limits (Problem::within_limits); 1: never"),
    };
  }

  // The defaults too, before any run (a build without pagmo).
  void check_problem(const Problem&) const override { check(params()); }

 protected:
  void check(const Params& p) const override {
    if (p.real("cmaes_share") > 0 && !registry_.contains("pagmo:cmaes"))
      throw InputError("solver 'hybrid': cmaes_share " + std::to_string(p.real("cmaes_share")) +
                       " needs pagmo:cmaes, which this build lacks (set cmaes_share=0)");
    if (p.real("collapse_share") > 0 && !registry_.contains("pagmo:de"))
      throw InputError("solver 'hybrid': collapse_share " + std::to_string(p.real("collapse_share")) +
                       " needs pagmo:de, which this build lacks (set collapse_share=0)");
    if (p.integer("collapse_min_runs") > p.integer("collapse_runs"))
      throw InputError("solver 'hybrid': collapse_min_runs " +
                       std::to_string(p.integer("collapse_min_runs")) + " exceeds collapse_runs " +
                       std::to_string(p.integer("collapse_runs")) +
                       " (the runs at least against the runs at most: set collapse_min_runs <= "
                       "collapse_runs)");
  }
  Outcome run(const Problem& problem, const RunContext& ctx) const override {
    const Params p = params();
    check(p);
    const long budget = ctx.budget;
    const long reserve = static_cast<long>(p.real("polish_share") * budget);
    const long local_budget = p.integer("local_budget");
    const int dim = problem.dimension();
    const std::unique_ptr<Optimizer> ga = registry_.create("ga"),
                                     local = registry_.create("nlopt:LD_SLSQP"),
                                     polish = registry_.create("ipopt");
    Outcome out;
    std::vector<double> best;
    double best_f = INFINITY;
    // With exact limits: the best answer of any stage that keeps the limits
    // themselves on the dense grid (within_limits at alpha 1), not only
    // within the check's tolerance. The exact rounds from the best point
    // (step 5) may end in a worse basin than such an answer (obstacles/k3/3
    // seed 6: 35.47 from a point 6.5e-4 over a torque limit, while stage 0
    // had found 34.53 within the limits); then it is the run's (step 5b).
    std::vector<double> kept;
    double kept_f = INFINITY;
    const bool keep_within = ctx.exact_limits && p.integer("keep_within") == 1,
               fallback_within = ctx.exact_limits && p.real("fallback_within") > 0;
    const double max_alpha = std::max(1.0, p.real("max_retime"));
    auto consider = [&](const Result& r) {
      if ((keep_within || fallback_within) && r.f < kept_f && static_cast<int>(r.x.size()) == dim &&
          !problem.within_limits(r.x.data(), 1.0).x.empty()) {
        kept = r.x;
        kept_f = r.f;
      }
      if (best.empty() || pick_best(problem, {{&best, best_f}, {&r.x, r.f}}) == 1) {
        best = r.x;
        best_f = r.f;
        return true;
      }
      return false;
    };
    // The cost cap (cost_cap): `end` is the budget until the cap stops the
    // SLSQP runs, then the calls so far and the polish's share (`reserve`).
    long end = budget;
    auto left = [&] { return end - ctx.used(); };
    const double cap = p.real("cost_cap") * static_cast<double>(budget),
                 derivative_cost = p.real("derivative_base") + p.real("derivative_per_gene") * dim;
    // The reserve's estimated cost: its calls at the mean of a value call's
    // and a derivative call's (Ipopt's polish makes mostly value calls, its
    // line search's; SLSQP's exact rounds about as many of each).
    const double reserve_cost = static_cast<double>(reserve) * (1 + derivative_cost) / 2;
    bool capped = false;
    long capped_at = 0;
    // The calls an SLSQP run of stages 2-3 may make (at most `want`): those
    // the budget leaves beside the reserve, and within the cap those whose
    // cost at the derivative's (the dearest kind) keeps the cost so far, theirs
    // and the reserve's estimated cost under it. Where the cap is what limits
    // them, the run is `capped` from then on.
    auto allowed = [&](long want) {
      const long by_budget = std::min(want, left() - reserve);
      if (cap <= 0 || capped) return by_budget;  // once capped, `end` holds the cap
      const CallCounts c = ctx.calls();
      const double spent = static_cast<double>(c.fitness + c.penalized + c.smooth_value) +
                           derivative_cost * static_cast<double>(c.smooth_derivatives);
      const double room = (cap - spent - reserve_cost) / derivative_cost;
      const long by_cap = room > 0 ? static_cast<long>(room) : 0;
      if (by_cap >= by_budget) return by_budget;
      capped = true;
      capped_at = ctx.used();
      end = capped_at + by_cap + reserve;
      return by_cap;
    };
    // The exchange rows found so far (share_rows): the local runs are made
    // on this view of the problem, so a run starts with the points between
    // the samples where earlier runs' optima broke a limit.
    const bool share = p.integer("share_rows") == 1;
    std::shared_ptr<const Problem> rows;
    auto on = [&]() -> const Problem& { return rows ? *rows : problem; };
    // After each run (and its `consider`): the rows of the views so far that
    // are near their limits at the best point or at the run's answer (the
    // rest dropped: each point costs as much as a sample in every call).
    const double within = p.real("row_within");
    auto keep_rows = [&](Result& r) {
      if (share) {
        std::vector<const Problem*> from;
        if (rows) from.push_back(rows.get());
        if (r.view) from.push_back(r.view.get());
        if (!from.empty()) rows = problem.with_rows_of(from, {best.data(), r.x.data()}, within);
      }
      r.view.reset();  // it refers to `rows` as it was
    };
    auto options = [&](const std::vector<double>* x0, long calls, std::uint64_t seed,
                       bool exact_limits = false) {
      RunOptions o;
      o.exact_limits = exact_limits;
      o.history = false;  // the hybrid's own log keeps the history
      if (x0) o.x0 = *x0;
      o.budget = std::max(1L, calls);
      o.seed = seed;
      o.threads = ctx.threads;
      return o;
    };

    // 0. The collapsed first segment (collapse_share): a global search of the
    // subspace the problem suggests, whose best (mapped back to the whole
    // point) is a member of the GA's first population unless the run was
    // given a start of its own; its calls come out of the whole budget.
    std::string collapse_said;
    long collapse_used = 0;
    std::optional<std::vector<double>> seeded = ctx.x0;
    std::vector<std::vector<double>> collapsed;
    const long collapse_budget = static_cast<long>(p.real("collapse_share") * budget);
    const std::vector<Problem::Pin> pins = problem.collapsed_start();
    if (collapse_budget >= 2 * p.integer("collapse_population") && !pins.empty() &&
        static_cast<int>(pins.size()) < dim) {
      const PinnedGenes sub(problem, pins);
      // (check() has made sure that min_runs <= runs.)
      const long runs = p.integer("collapse_runs"), min_runs = p.integer("collapse_min_runs");
      const std::string solver = "pagmo:de";
      double sub_best = INFINITY;
      long sub_calls = 0;
      std::vector<std::pair<double, std::vector<double>>> found;
      for (long k = 0; k < runs && (k < min_runs || !std::isfinite(sub_best)); ++k) {
        std::unique_ptr<Optimizer> de = registry_.create("pagmo:de");
        de->configure({{"population", std::to_string(p.integer("collapse_population"))},
                       {"variant", std::to_string(p.integer("collapse_variant"))},
                       {"F", std::to_string(p.real("collapse_F"))},
                       {"CR", std::to_string(p.real("collapse_CR"))}});
        Result c =
            de->minimize(sub, options(nullptr, collapse_budget, ctx.seed + 15485863 * (k + 1)));
        sub_calls += c.evaluations.fitness;
        collapse_used = sub_calls;
        if (static_cast<int>(c.x.size()) == sub.dimension()) {
          c.x = sub.full(c.x);
          consider(c);
          sub_best = std::min(sub_best, c.f);
          found.emplace_back(c.f, c.x);
        }
        c.solver = solver + " (collapsed first segment)";
        out.stages.push_back(std::move(c));
      }
      std::stable_sort(found.begin(), found.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      if (!found.empty() && !seeded) seeded = found.front().second;
      if (p.integer("collapse_polish") == 1)
        for (auto& f : found) collapsed.push_back(std::move(f.second));
      collapse_said = "collapsed first segment (" + solver + ", " +
                      std::to_string(sub.dimension()) + " genes, " + std::to_string(found.size()) +
                      " runs): " + std::to_string(sub_calls) + " calls, f " +
                      std::to_string(sub_best) + "; ";
    }

    // 1. The GA.
    // (A second run of stage 0 is paid for by the GA.)
    const long ga_budget =
        std::max(1L, static_cast<long>(p.real("global_share") * budget) -
                         std::max(0L, collapse_used - collapse_budget));
    Result g = ga->minimize(problem, options(seeded ? &*seeded : nullptr, ga_budget, ctx.seed));
    consider(g);
    std::vector<std::vector<double>> starts = g.candidates;
    if (starts.empty()) starts.push_back(g.x);
    starts.resize(std::min<size_t>(starts.size(), p.integer("starts")));
    std::string ga_said = "GA " + std::to_string(g.evaluations.fitness) + " calls, f " +
                          std::to_string(g.f);
    g.solver = "ga";
    out.stages.push_back(std::move(g));

    // 1b. CMA-ES, a second global search of another kind from its own
    // populations, restarted with a doubled population each time it stops
    // before its share is used (IPOP-CMA-ES, Auger and Hansen 2005): the
    // restarts' champions, best first, are the first points SLSQP refines
    // (other basins than the GA's niches).
    const long cmaes_budget =
        std::min(static_cast<long>(p.real("cmaes_share") * budget), left() - reserve);
    if (cmaes_budget > 0) {
      const long start_calls = ctx.used();
      std::vector<std::pair<double, std::vector<double>>> champions;
      long population = p.integer("cmaes_population");
      int restarts = 0;
      while (cmaes_budget - (ctx.used() - start_calls) >= 10 * population) {
        std::unique_ptr<Optimizer> cmaes = registry_.create("pagmo:cmaes");
        cmaes->configure({{"population", std::to_string(population)}});
        Result c = cmaes->minimize(
            problem, options(nullptr, cmaes_budget - (ctx.used() - start_calls),
                             ctx.seed + 104729 * (restarts + 1)));
        consider(c);
        champions.emplace_back(c.f, c.x);
        ++restarts;
        population *= 2;
        c.solver = "pagmo:cmaes";
        out.stages.push_back(std::move(c));
      }
      std::stable_sort(champions.begin(), champions.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      for (size_t i = 0; i < champions.size(); ++i)
        starts.insert(starts.begin() + static_cast<long>(i), champions[i].second);
      ga_said += "; CMA-ES " + std::to_string(ctx.used() - start_calls) + " calls in " +
                 std::to_string(restarts) + " runs, f " +
                 std::to_string(champions.empty() ? INFINITY : champions.front().first);
    }
    starts.insert(starts.begin(), collapsed.begin(), collapsed.end());

    // 2. SLSQP from each niche.
    int refined = 0;
    std::uint64_t stream = 1;
    int slowed_starts = 0;
    for (std::vector<double> x0 : starts) {
      if (allowed(local_budget) < 1) break;
      // A start over a torque limit on the dense grid is traversed slower
      // first, if that keeps the limits (retime_starts): that point is an
      // answer itself, and SLSQP starts from it inside the limits (from the
      // point itself it can leave the basin: obstacles/k3/2 seed 6, stage
      // 0's 34.523, 2.2e-3 over a limit, went to 35.126; slowed 1.002
      // times, 34.526 within the limits).
      if (p.integer("retime_starts") == 1 && static_cast<int>(x0.size()) == dim &&
          left() - reserve >= 2) {
        const Problem::Retimed w = problem.within_limits(x0.data(), max_alpha);
        if (!w.x.empty() && w.alpha > 1) {
          Result t;
          t.x = w.x;
          t.f = problem.fitness(t.x.data());
          consider(t);
          x0 = w.x;
          ++slowed_starts;
        }
      }
      Result r = local->minimize(
          on(), options(&x0, allowed(local_budget), ctx.seed + 7919 * stream++));
      ++refined;
      consider(r);
      keep_rows(r);
      out.candidates.push_back(r.x);
    }
    const double after_niches = best_f;

    // 3. Monotonic basin hopping from the best.
    Rng rng(ctx.seed * 0x9E3779B97F4A7C15ULL + 17);
    HopSchedule schedule(p.real("perturbation"), p.real("far_perturbation"),
                         p.integer("far_after"));
    const long reset_genes = p.integer("reset_genes");
    int hops = 0, accepted = 0, far = 0;
    for (long calls; (calls = allowed(local_budget)) >= std::min(local_budget, 50L);) {
      std::vector<double> y = best;
      if (reset_genes > 0) {
        y = reset_hop(std::move(y), problem.lower(), problem.upper(), reset_genes, rng);
      } else {
        const double step = schedule.step();
        far += schedule.far_next();
        for (int i = 0; i < dim; ++i) {
          const double lo = problem.lower()[i], hi = problem.upper()[i];
          y[i] = std::clamp(y[i] + step * (hi - lo) * rng.uniform(-1.0, 1.0), lo, hi);
        }
      }
      Result r = local->minimize(on(), options(&y, calls, ctx.seed + 7919 * stream++));
      ++hops;
      const bool better = consider(r);
      accepted += better;
      schedule.record(better);
      keep_rows(r);
    }
    const double after_hops = best_f;

    // 4. Ipopt's polish of the best, with the exchange method's exact rounds
    // (the limits themselves between the samples); 5. if its answer still
    // exceeds a limit within the dense check's tolerance (its rounds did not
    // fit: Ipopt's L-BFGS starts again each round), SLSQP's exact rounds
    // from the best with the last `exact_share` (a few hundred calls).
    // A verified answer of converged exact rounds is the run's even at a
    // higher fitness than the point before, which exceeded a limit.
    const long exact_reserve =
        ctx.exact_limits ? static_cast<long>(p.real("exact_share") * budget) : 0;
    auto take_exact = [&](const Result& r) {
      if (r.status == Status::converged && std::isfinite(r.f) && problem.acceptable(r.x.data())) {
        best = r.x;
        best_f = r.f;
      } else {
        consider(r);
      }
    };
    std::string polish_said = "no budget left for Ipopt";
    out.status = Status::budget_exhausted;
    if (left() - exact_reserve >= 1) {
      Result r = polish->minimize(on(), options(&best, left() - exact_reserve,
                                                ctx.seed + 7919 * stream++, ctx.exact_limits));
      take_exact(r);
      keep_rows(r);
      out.status = r.status;
      polish_said = "Ipopt: " + r.message;
      r.solver = "ipopt";
      out.stages.push_back(std::move(r));
    }
    if (ctx.exact_limits && left() >= 1 && problem.exchange(best.data(), true)) {
      Result r = local->minimize(on(), options(&best, left(), ctx.seed + 7919 * stream++, true));
      take_exact(r);
      keep_rows(r);
      if (r.status == Status::converged) out.status = r.status;
      polish_said += "; SLSQP for the exact limits: " + r.message;
      r.solver = "nlopt:LD_SLSQP";
      out.stages.push_back(std::move(r));
    }
    // 5b. The best answer within the limits, if better (see `kept`).
    std::string kept_said;
    if (keep_within && !kept.empty() && kept_f < best_f) {
      kept_said = "; an earlier answer within the limits (f " + std::to_string(kept_f) +
                  ") is better than the polished one (f " + std::to_string(best_f) + "): taken";
      best = kept;
      best_f = kept_f;
    }
    // 6. The same path slower, just enough to keep the torque limits on the
    // dense grid where the exact rounds left it over them by less than the
    // check's tolerance (uncounted dense scans, no problem call).
    std::string retimed;
    auto retimed_said = [](double alpha) {
      char a[32];
      std::snprintf(a, sizeof a, "%.9f", alpha);
      return std::string("retimed: the same path ") + a +
             " times slower keeps the torque limits on the dense grid";
    };
    // (With max_retime 1, within_limits only says whether the answer keeps
    // the limits: empty if not, for step 7.)
    const Problem::Retimed slowed =
        ctx.exact_limits ? problem.within_limits(best.data(), max_alpha) : Problem::Retimed{};
    // Whether the answer keeps the torque limits themselves (step 8).
    bool keeps_limits = !slowed.x.empty();
    if (ctx.exact_limits && max_alpha > 1) {
      if (slowed.x.empty()) {
        retimed = "; not retimed (no slowing up to " + std::to_string(max_alpha) +
                  " keeps the torque limits)";
      } else if (slowed.alpha > 1) {
        best = slowed.x;
        retimed = "; " + retimed_said(slowed.alpha);
      }
    }
    // 7. Where the answer is verified but still over a torque limit that no
    // slowing brings it under (gravity holds the peak, so the dynamic part
    // that a slower traversal scales down is not what exceeds it), SLSQP's
    // exact rounds once more from it, on the view whose limits are tightened
    // just beyond the rounds' precision (Problem::tightened; the trajectory
    // problem: by 3e-5, so that its rows are added 2e-5 under the limit).
    // Taken if that answer is verified and keeps the limits (itself, or
    // slowed by within_limits); else the answer stays as it is.
    if (ctx.exact_limits && p.integer("tighten") == 1 && left() >= 1 && slowed.x.empty() &&
        problem.acceptable(best.data())) {
      const std::unique_ptr<Problem> tight = on().tightened();
      if (tight) {
        Result r = local->minimize(*tight, options(&best, left(), ctx.seed + 7919 * stream++, true));
        r.view.reset();  // a view of `tight`
        const Problem::Retimed k = std::isfinite(r.f) && problem.acceptable(r.x.data())
                                       ? problem.within_limits(r.x.data(), max_alpha)
                                       : Problem::Retimed{};
        if (!k.x.empty()) {
          best = k.x;
          best_f = r.f;
          keeps_limits = true;
          retimed = "; tightened: SLSQP's exact rounds with tighter torque limits keep "
                    "the limits on the dense grid (" + r.message + ")" +
                    (k.alpha > 1 ? "; " + retimed_said(k.alpha) : std::string());
        } else {
          retimed += "; tightened: SLSQP's answer with tighter torque limits does not keep "
                     "the limits either, not taken (" + r.message + ")";
        }
        r.solver = "nlopt:LD_SLSQP";
        out.stages.push_back(std::move(r));
      }
    }
    // 8. Where the answer still exceeds a limit (by less than the check's
    // tolerance: step 7 did not keep it, or found no budget left), the best
    // answer of any stage that keeps every limit on the dense grid is the
    // run's if it costs at most `fallback_within` more fitness (payload/x2/3
    // seed 4: SLSQP's exact rounds used the budget up at a peak of 1.0006;
    // the answer within the limits 0.34% higher). One that costs more is
    // not taken: the answer is verified, and a far worse basin is not what
    // a limit exceeded by less than the tolerance is worth by default (an
    // answer that is not verified gives way whatever the cost).
    if (fallback_within && !keeps_limits && !kept.empty() && problem.acceptable(kept.data())) {
      const double most = p.real("fallback_within");
      const bool take = kept_f <= best_f * (1 + most) || !problem.acceptable(best.data());
      char higher[32];
      std::snprintf(higher, sizeof higher, "%.3g%%", 100 * (kept_f / best_f - 1));
      retimed += "; the answer (f " + std::to_string(best_f) +
                 ") exceeds a torque limit on the dense grid: the best earlier answer within "
                 "the limits (f " + std::to_string(kept_f) + ", " + higher + " higher) " +
                 (take ? "taken" : "not taken (fallback_within " + std::to_string(most) + ")");
      if (take) {
        best = kept;
        best_f = kept_f;
      }
    }
    out.x = best;
    out.message = collapse_said + ga_said + "; SLSQP from " + std::to_string(refined) + " starts (" +
                  std::to_string(slowed_starts) + " slowed into the limits first): f " +
                  std::to_string(after_niches) + "; " + std::to_string(hops) + " basin hops (" +
                  (reset_genes > 0 ? std::to_string(reset_genes) + " genes redrawn each"
                                   : std::to_string(far) + " far") +
                  "), " + std::to_string(accepted) + " accepted: f " +
                  std::to_string(after_hops) +
                  (capped ? " (stopped by cost_cap after " + std::to_string(capped_at) + " calls)"
                          : std::string()) +
                  "; " + polish_said + kept_said + retimed;
    if (share)
      out.message += "; " +
                     std::to_string(rows ? rows->num_constraints() - problem.num_constraints() : 0) +
                     " exchange rows shared between the runs";
    return out;
  }

 private:
  const Registry& registry_;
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

void register_hybrid(Registry& registry) {
  registry.add("hybrid",
               "the flagship hybrid: the GA and CMA-ES, SLSQP from their champions and the GA "
               "archive's niches, monotonic basin hopping with SLSQP, Ipopt's polish "
               "(src/optimizers/hybrid.hpp)",
               {"hybrid"}, [&registry](const std::string&) { return std::make_unique<Hybrid>(registry); });
}

}  // namespace armplan
