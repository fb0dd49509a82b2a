// The hybrid: its stages, each against an independent oracle (a run of the
// stage's solver by hand, a scan of the dense grid, the suite's references).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <map>
#include <tuple>

#include "optimizers/smooth_tools.hpp"
#include "util/clock.hpp"
#include "armplan/core/evaluation_log.hpp"

#include "armplan/solvers/solvers.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/optimizers/chain.hpp"
#include "armplan/optimizers/hybrid.hpp"
#include "armplan/solution/solution.hpp"
#include "optimizers/hybrid_solver.hpp"
#include "solvers/ipopt/ipopt_solver.hpp"
#include "core/pinned_genes.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"
#include "hybrid_util.hpp"
#include "solver_util.hpp"

using namespace armplan;
using namespace armplan::testing_util;

// The hybrid (src/optimizers/hybrid.hpp) reaches the best known basin of
// paper-free on a seed where ga>ipopt stops in the second one (+1.75%): the
// oracle is the independent reference, 11.813 (a long
// differential-evolution run of an independent model of the problem),
// within 0.1%; verified; within its budget; the same point from the same
// seed. And on paper-obstacle, with no clearance margin, the exchange
// method's verified optimum: within 0.1% of the paper fitness of the best
// basin on the 99 samples (17.068, which grazes the obstacle between them).
// On both, the torque limits hold between the samples to the exchange
// method's precision (its exact rounds), not only within the dense check's
// tolerance (1e-3).
TEST(Hybrid, ReachesTheBestKnownBasins) {
  const std::map<std::string, double> best = {{"paper-free", 11.813}, {"paper-obstacle", 17.068}};
  for (const auto& [scenario, reference] : best) {
    const TrajectoryProblem p(*builtin_scenario(scenario));
    // paper-free: seed 3, where ga>ipopt stops in the second basin (12.02);
    // paper-obstacle: seed 2.
    for (std::uint64_t seed : {scenario == "paper-free" ? 3 : 2}) {
      RunOptions o;
      o.seed = seed;
      const Result r = run_spec(default_registry(), "hybrid", p, o);
      const Verification v = p.verify(r.x.data());
      EXPECT_TRUE(v.feasible) << scenario << " seed " << seed << ": " << r.message;
      EXPECT_LE(v.peak_torque_ratio, 1 + kExchangeTorqueSlack) << scenario << ": " << r.message;
      EXPECT_LE(r.f, reference * 1.001) << scenario << " seed " << seed << ": " << r.message;
      EXPECT_GE(r.f, reference * 0.999) << "better than the best known: check the oracle";
      EXPECT_LE(r.calls.total(), 19000 + 50);
      std::printf("%s seed %d: hybrid %.4f (peak %.5f, clearance %.5f), %ld calls: %s\n",
                  scenario.c_str(), int(seed), r.f, v.peak_torque_ratio, v.min_clearance,
                  r.calls.total(), r.message.c_str());
      if (scenario == "paper-free") {
        const Result again = run_spec(default_registry(), "hybrid", p, o);
        EXPECT_EQ(again.x, r.x);
      }
    }
  }
}

// The hybrid's CMA-ES stage (IPOP-CMA-ES): after the GA's share, pagmo's
// CMA-ES from its own random population, restarted with a doubled population
// while ten generations of it fit in what is left of its share; the best
// champion is the first point SLSQP refines. Oracles: the shares of the
// budget; each CMA-ES run reproduced by pagmo:cmaes
// alone with the population, budget and seed the rule gives it; the first
// refinement reproduced by SLSQP alone from that champion.
TEST(Hybrid, CmaesRestartsWithADoubledPopulationAndItsChampionIsRefinedFirst) {
  // payload/x3/3, seed 5, where the first CMA-ES run stops (its ftol)
  // before the half of the budget given to it here and the restart's
  // champion is the better one (so the order of the starts is tested).
  const TrajectoryProblem p(suite_instance("payload/x3/3"));
  const long budget = 19000, ga_budget = 3800, cmaes_budget = 9500;
  RunOptions o;
  o.seed = 5;
  o.budget = budget;
  std::unique_ptr<Optimizer> hybrid = default_registry().create("hybrid");
  hybrid->configure({{"global_share", "0.2"}, {"cmaes_share", "0.5"}, {"collapse_share", "0"}});
  const Result r = hybrid->minimize(p, o);
  ASSERT_GE(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[0].solver, "ga");
  EXPECT_EQ(r.stages[0].calls.total(), ga_budget);

  long spent = 0, population = 20;
  size_t stage = 1, champion_stage = 0;
  std::vector<double> champion;
  double champion_f = INFINITY;
  while (cmaes_budget - spent >= 10 * population) {
    ASSERT_LT(stage, r.stages.size());
    const Result& c = r.stages[stage];
    EXPECT_EQ(c.solver, "pagmo:cmaes");
    std::unique_ptr<Optimizer> alone = default_registry().create("pagmo:cmaes");
    alone->configure({{"population", std::to_string(population)}});
    RunOptions co;
    co.budget = cmaes_budget - spent;
    co.seed = derive_seed(o.seed, SeedStream::cmaes, stage);
    const Result a = alone->minimize(p, co);
    EXPECT_EQ(c.x, a.x) << "run " << stage;
    EXPECT_EQ(c.calls.total(), a.calls.total()) << "run " << stage;
    if (a.f < champion_f) {
      champion_f = a.f;
      champion = a.x;
      champion_stage = stage;
    }
    spent += a.calls.total();
    population *= 2;
    ++stage;
  }
  EXPECT_GE(stage, 3u) << "at least one restart (CMA-ES stops early on this problem)";
  EXPECT_GT(champion_stage, 1u) << "the best champion is a restart's (not the first in order)";
  EXPECT_LE(spent, cmaes_budget);
  ASSERT_LT(stage, r.stages.size());
  EXPECT_NE(r.stages[stage].solver, "pagmo:cmaes") << "no run beyond the rule";
  const StageRecord* cmaes = record_of(r).stage(HybridStage::cmaes);
  ASSERT_NE(cmaes, nullptr);
  EXPECT_EQ(cmaes->runs, static_cast<long>(stage - 1));
  EXPECT_EQ(cmaes->calls, spent);
  EXPECT_EQ(cmaes->best, champion_f);

  RunOptions so;
  so.x0 = champion;
  so.exact_limits = false;  // the hybrid's screening runs (its polish has them)
  so.budget = 400;  // local_budget: less than the budget left after the reserve
  so.seed = derive_seed(o.seed, SeedStream::local, 1);
  const Result first = default_registry().create("nlopt:LD_SLSQP")->minimize(p, so);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_EQ(r.candidates[0], first.x);
  EXPECT_LE(r.calls.total(), budget + 50);
}

// The basin hops' schedule against a hand-written sequence: near steps,
// one far step after `far_after` rejections in a row, the count reset by an
// accepted hop or by the far hop; far 0: always near.
TEST(Hybrid, HopScheduleTakesOneFarHopAfterEnoughRejections) {
  HopSchedule s(0.1, 0.5, 3);
  // accepted?  r r a r r r [far] r r r [far] a ...
  const std::vector<bool> accepted = {false, false, true,  false, false, false,
                                      false, false, false, false, false, true};
  const std::vector<double> expected = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
                                        0.5, 0.1, 0.1, 0.1, 0.5, 0.1};
  for (size_t i = 0; i < accepted.size(); ++i) {
    EXPECT_EQ(s.step(), expected[i]) << "hop " << i;
    EXPECT_EQ(s.far_next(), expected[i] == 0.5) << "hop " << i;
    s.record(accepted[i]);
  }
  HopSchedule accepted_far(0.1, 0.5, 1);
  accepted_far.record(false);
  EXPECT_EQ(accepted_far.step(), 0.5);
  accepted_far.record(true);  // the far hop accepted
  EXPECT_EQ(accepted_far.step(), 0.1);
  HopSchedule never(0.1, 0, 1);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(never.step(), 0.1);
    never.record(false);
  }
}

// The default basin hop (reset_hop): exactly `genes` genes redrawn, each
// gene as often as any other (genes/n of the hops, a binomial count within
// 4 sigma), every pair of genes as often as any other (without
// replacement: genes (genes - 1) / (n (n - 1))), the redrawn values uniform
// on their own ranges (the mean, the variance (hi - lo)^2 / 12 and the
// quartiles of the uniform law, each within 4 standard errors), the other
// genes kept bit for bit.
TEST(Hybrid, ResetHopRedrawsAFewGenesUniformly) {
  const std::vector<double> lower = {-3, -3, -3, -1, -0.8, -0.8, -0.8, 0.1, 0.1},
                            upper = {3, 3, 3, 1, 0.8, 0.8, 0.8, 8, 8};
  std::vector<double> x(9);
  for (int i = 0; i < 9; ++i) x[i] = lower[i] + (upper[i] - lower[i]) * (i + 1) / 11.0;
  const int n = 9, genes = 3, draws = 40000;
  Rng rng(12345);
  std::vector<int> chosen(n, 0);
  std::vector<std::vector<int>> pairs(n, std::vector<int>(n, 0));
  std::vector<double> sum(n, 0), sum2(n, 0);
  std::vector<int> below_quarter(n, 0), below_half(n, 0);
  for (int d = 0; d < draws; ++d) {
    const std::vector<double> y = reset_hop(x, lower, upper, genes, rng);
    ASSERT_EQ(y.size(), x.size());
    std::vector<int> changed;
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(y[i], lower[i]);
      ASSERT_LT(y[i], upper[i]);
      if (y[i] != x[i]) {
        changed.push_back(i);
        const double u = (y[i] - lower[i]) / (upper[i] - lower[i]);
        sum[i] += u;
        sum2[i] += u * u;
        below_quarter[i] += u < 0.25;
        below_half[i] += u < 0.5;
      }
    }
    ASSERT_EQ(changed.size(), size_t(genes)) << "draw " << d;
    for (int i : changed) {
      ++chosen[i];
      for (int j : changed)
        if (j > i) ++pairs[i][j];
    }
  }
  const auto within = [](double count, double trials, double p) {
    return std::abs(count - trials * p) <= 4 * std::sqrt(trials * p * (1 - p));
  };
  const double p_pair = double(genes * (genes - 1)) / (n * (n - 1));
  for (int i = 0; i < n; ++i) {
    EXPECT_TRUE(within(chosen[i], draws, double(genes) / n)) << "gene " << i << ": " << chosen[i];
    for (int j = i + 1; j < n; ++j)
      EXPECT_TRUE(within(pairs[i][j], draws, p_pair)) << i << "," << j << ": " << pairs[i][j];
    const double m = chosen[i], mean = sum[i] / m, var = sum2[i] / m - mean * mean;
    EXPECT_NEAR(mean, 0.5, 4 * std::sqrt(1.0 / 12 / m)) << "gene " << i;
    EXPECT_NEAR(var, 1.0 / 12, 4 * std::sqrt((1.0 / 80 - 1.0 / 144) / m)) << "gene " << i;
    EXPECT_TRUE(within(below_quarter[i], m, 0.25)) << "gene " << i;
    EXPECT_TRUE(within(below_half[i], m, 0.5)) << "gene " << i;
  }
  // More genes than the vector has: all redrawn; none: the point itself.
  const std::vector<double> all = reset_hop(x, lower, upper, 50, rng);
  for (int i = 0; i < n; ++i) EXPECT_NE(all[i], x[i]) << "gene " << i;
  EXPECT_EQ(reset_hop(x, lower, upper, 0, rng), x);
}

// The reset hops in the hybrid: on payload/x3/3, seed 1, every niche and
// CMA-ES run ends in the basin at 23.35 (+33% over the suite's reference,
// 17.59, an independent record: the best verified run of all suite
// benches); the near hops (reset_genes=0) stay there, the default's hops
// that redraw 3 genes reach the reference's basin. Both verified.
TEST(Hybrid, ResetHopsReachTheBasinTheNearHopsMiss) {
  const double reference = suite_reference("payload/x3/3");
  const TrajectoryProblem p(suite_instance("payload/x3/3"));
  RunOptions o;
  o.seed = 1;
  o.threads = 1;
  std::unique_ptr<Optimizer> reset = default_registry().create("hybrid"),
                             near = default_registry().create("hybrid");
  // Without the collapsed first segment's search, which reaches that basin
  // by another way (this test tells the hops apart).
  reset->configure({{"collapse_share", "0"}});
  near->configure({{"reset_genes", "0"}, {"collapse_share", "0"}});
  const Result r = reset->minimize(p, o), n = near->minimize(p, o);
  EXPECT_TRUE(p.verify(r.x.data()).feasible) << r.message;
  EXPECT_TRUE(p.verify(n.x.data()).feasible) << n.message;
  EXPECT_EQ(record_of(r).reset_genes, 3);
  EXPECT_EQ(record_of(n).reset_genes, 0);
  ASSERT_NE(record_of(r).stage(HybridStage::hops), nullptr);
  EXPECT_GT(record_of(r).stage(HybridStage::hops)->runs, 0);
  EXPECT_LE(r.f, reference * 1.01) << r.message;
  EXPECT_GE(r.f, reference * 0.999) << "better than the reference: check the oracle";
  EXPECT_GT(n.f, reference * 1.2) << "the near hops now reach it too: the test no longer "
                                     "tells the hops apart; "
                                  << n.message;
}

// The same seed gives the same run, call for call, when the run is long
// enough for the order of the linear algebra's rounding to show: the
// hybrid's Ipopt polish on arms/n3/5 seed 2 runs to its budget (about 270
// iterations on the shared exchange rows). With ATLAS's LAPACK and BLAS (the
// system's alternatives here) the polish took 264 iterations in some runs
// and 277 in others, in one process as in separate ones; with the reference
// ones (ARMPLAN_REFERENCE_BLAS_LAPACK, top-level CMakeLists.txt) every run is the
// same; built with it OFF this test failed in 2 of 2 runs (docs/architecture.md,
// "Reproducibility"). The oracle is the first run.
TEST(Hybrid, SameSeedSameCallsWhenIpoptRunsLong) {
  const TrajectoryProblem p(suite_instance("arms/n3/5"));
  RunOptions o;
  o.seed = 2;
  o.threads = 1;
  const Result first = run_spec(default_registry(), "hybrid", p, o);
  ASSERT_GE(first.stages.size(), 3u);
  const Result& polish = first.stages[first.stages.size() - 2];
  ASSERT_EQ(polish.solver, "ipopt") << first.message;
  ASSERT_EQ(polish.status, Status::budget_exhausted) << "the polish converges now: the test no "
                                                        "longer runs it long; "
                                                     << polish.message;
  for (int again = 0; again < 3; ++again) {
    const Result r = run_spec(default_registry(), "hybrid", p, o);
    EXPECT_EQ(r.x, first.x) << "run " << again + 2;
    EXPECT_EQ(r.calls.smooth_value, first.calls.smooth_value) << "run " << again + 2;
    EXPECT_EQ(r.calls.smooth_derivatives, first.calls.smooth_derivatives) << "run " << again + 2;
    EXPECT_EQ(r.stages[r.stages.size() - 2].message, polish.message) << "run " << again + 2;
  }
}

// Stage 0, the collapsed first segment (collapse_share, 0.08): pagmo's DE on
// the subspace TrajectoryProblem::collapsed_start gives (the first via
// posture at the start's, t_1 at its 0.1 s bound), its best a member of the
// GA's first population. On obstacles/k1/1, seed 5, the hybrid without it
// ends 2.5% above the suite's reference (the premise, checked; the best
// verified run of all suite benches, an independent record: its best
// known point has t_1 = 0.1 s and the via posture at the start's), with it
// within 1%: the basin that stage opens. The stage's point has the pins,
// its calls are its share, and the GA's best is at least as good (it was
// seeded with that point and keeps its best).
TEST(Hybrid, CollapsedFirstSegmentOpensTheBasinTheOtherStagesMiss) {
  const double reference = suite_reference("obstacles/k1/1");
  const TrajectoryProblem p(suite_instance("obstacles/k1/1"));
  RunOptions o = one_thread_run(19000);
  o.seed = 5;
  const Result without = hybrid_with(p, o, {});
  ASSERT_GT(without.f, reference * 1.02) << "the premise: the other stages miss it; "
                                         << without.message;
  const Result r = run_spec(default_registry(), "hybrid", p, o);
  EXPECT_TRUE(p.verify(r.x.data()).feasible) << r.message;
  EXPECT_LE(r.f, reference * 1.01) << r.message;
  EXPECT_GE(r.f, reference * 0.999) << "better than the reference: check the oracle";
  ASSERT_GE(r.stages.size(), 3u);  // stage 0 twice (collapse_min_runs), the GA
  for (int k = 0; k < 2; ++k) {
    const Result& c = r.stages[k];
    EXPECT_EQ(c.solver, "pagmo:de (collapsed first segment)");
    for (const Collapsible::Pin& pin : p.collapsed_start()) EXPECT_EQ(c.x[pin.gene], pin.value);
    EXPECT_LE(c.calls.total(), static_cast<long>(0.08 * 19000));
    EXPECT_GE(c.calls.total(), static_cast<long>(0.08 * 19000) - 15);  // its population's last generation
    EXPECT_LE(r.stages[2].f, c.f);
  }
  EXPECT_EQ(r.stages[2].solver, "ga");
  EXPECT_LE(r.calls.total(), o.budget);
}

// Stage 0 runs twice by default (collapse_min_runs, 2) even when its first
// run finds a feasible point, the second with another seed and a share of
// its own that the GA pays for. obstacles/k1/1, seed 1, budget 4,000
// (stage 0's share 320 calls): the first run's best is feasible (checked on
// the problem); the second is, bit for bit, pagmo's DE run here by hand on
// the subspace (PinnedGenes at the problem's pins) with the second seed
// (derive_seed's second of its stream) and the share; the GA's calls are its 30% less the
// two runs' calls beyond one share, and its best is at least the better
// run's. With collapse_min_runs=1, one run (the same first run) and the GA
// with its whole share.
TEST(Hybrid, CollapsedSearchRunsTwiceByDefault) {
  const TrajectoryProblem p(suite_instance("obstacles/k1/1"));
  RunOptions o = one_thread_run(4000);
  o.seed = 1;
  const Result r = run_spec(default_registry(), "hybrid", p, o);
  ASSERT_GE(r.stages.size(), 3u);
  const Result &first = r.stages[0], &second = r.stages[1], &ga = r.stages[2];
  ASSERT_EQ(first.solver, "pagmo:de (collapsed first segment)");
  ASSERT_TRUE(std::isfinite(p.criteria(first.x.data()).fitness))
      << "the premise: the first run finds a feasible point; " << r.message;
  ASSERT_EQ(second.solver, "pagmo:de (collapsed first segment)");
  ASSERT_EQ(ga.solver, "ga");
  const long share = static_cast<long>(0.08 * 4000);

  const PinnedGenes sub(p, p.collapsed_start());
  const std::unique_ptr<Optimizer> de = default_registry().create("pagmo:de");
  de->configure({{"population", "15"}, {"variant", "6"}, {"F", "0.8"}, {"CR", "0.7"}});
  RunOptions so;
  so.budget = share;
  so.seed = derive_seed(o.seed, SeedStream::collapse, 2);
  so.threads = 1;
  const Result by_hand = de->minimize(sub, so);
  EXPECT_EQ(second.x, sub.full(by_hand.x));
  EXPECT_EQ(second.f, by_hand.f);
  EXPECT_EQ(second.f, p.criteria(second.x.data()).fitness);
  EXPECT_NE(first.x, second.x);

  EXPECT_EQ(ga.calls.total(), static_cast<long>(0.3 * 4000) -
                                  (first.calls.total() + second.calls.total() - share));
  EXPECT_LE(ga.f, std::min(first.f, second.f));
  EXPECT_LE(r.calls.total(), o.budget + 50);  // the polish's last iteration may overrun

  expect_stage0_once(p, o, first, {{"collapse_min_runs", "1"}});
}

// Stage 0 runs again, with another seed and its own share, when its first
// run finds no feasible point (collapse_runs, 2; here with
// collapse_min_runs=1, so that only that makes it run again), and the GA
// pays for it.
// obstacles/k3/2, seed 2, budget 4,000 (stage 0's share 320 calls): the
// first run's best collides (its paper fitness is infinite: checked here
// on the problem), the second's does not; both have the pins; the GA's
// calls are its 30% less the second run's; the GA's best is at least the
// second run's (its first population has that point). With collapse_runs=1
// and collapse_min_runs=1 the GA has its whole share.
TEST(Hybrid, CollapsedSearchRunsAgainWhenItFindsNoFeasiblePoint) {
  const TrajectoryProblem p(suite_instance("obstacles/k3/2"));
  RunOptions o = one_thread_run(4000);
  o.seed = 2;
  const Result r = hybrid_with(p, o, {{"collapse_share", "0.08"}, {"collapse_min_runs", "1"}});
  ASSERT_GE(r.stages.size(), 3u);
  const Result &first = r.stages[0], &second = r.stages[1], &ga = r.stages[2];
  ASSERT_EQ(first.solver, "pagmo:de (collapsed first segment)");
  ASSERT_FALSE(std::isfinite(p.criteria(first.x.data()).fitness))
      << "the premise: the first run finds no feasible point; " << r.message;
  EXPECT_FALSE(std::isfinite(first.f));
  ASSERT_EQ(second.solver, "pagmo:de (collapsed first segment)");
  EXPECT_TRUE(std::isfinite(p.criteria(second.x.data()).fitness));
  EXPECT_EQ(second.f, p.criteria(second.x.data()).fitness);
  EXPECT_NE(first.x, second.x);
  for (const Collapsible::Pin& pin : p.collapsed_start()) {
    EXPECT_EQ(first.x[pin.gene], pin.value);
    EXPECT_EQ(second.x[pin.gene], pin.value);
  }
  const long share = static_cast<long>(0.08 * 4000);
  EXPECT_LE(first.calls.total(), share);
  EXPECT_LE(second.calls.total(), share);
  ASSERT_EQ(ga.solver, "ga");
  EXPECT_EQ(ga.calls.total(), static_cast<long>(0.3 * 4000) - second.calls.total() -
                                  (first.calls.total() - share));
  EXPECT_LE(ga.f, second.f);
  EXPECT_LE(r.calls.total(), o.budget + 50);  // the polish's last iteration may overrun

  expect_stage0_once(p, o, first, {{"collapse_runs", "1"}, {"collapse_min_runs", "1"}});
}

// The hybrid's record (Result::report) accounts for the run: its stages in
// the documented order, each stage's runs the sub-results it left in
// Result::stages (and the niches' refinements in Result::candidates), and
// their calls adding up to every call the problem's log counted; the
// solution.json of the run carries the same records.
TEST(Hybrid, StageRecordsAccountForEveryCall) {
  const TrajectoryProblem p(*builtin_scenario("paper-obstacle"));
  const RunOptions o = one_thread_run(6000);
  const Result r = hybrid_with(p, o, {{"collapse_share", "0.08"}});  // the default, every stage
  const HybridRecord& h = record_of(r);
  long calls = 0;
  int last = -1;
  for (const StageRecord& st : h.stages) {
    calls += st.calls;
    EXPECT_GT(static_cast<int>(st.stage), last) << to_string(st.stage) << ": out of order";
    last = static_cast<int>(st.stage);
    EXPECT_GE(st.wall_time_s, 0.0);
  }
  EXPECT_EQ(calls, r.calls.total());
  auto results_named = [&](const std::string& solver) {
    return static_cast<long>(std::count_if(r.stages.begin(), r.stages.end(),
                                           [&](const Result& s) { return s.solver == solver; }));
  };
  ASSERT_NE(h.stage(HybridStage::collapse), nullptr);
  EXPECT_EQ(h.stage(HybridStage::collapse)->runs, results_named("pagmo:de (collapsed first segment)"));
  EXPECT_EQ(h.stage(HybridStage::ga)->runs, results_named("ga"));
  EXPECT_EQ(h.stage(HybridStage::cmaes)->runs, results_named("pagmo:cmaes"));
  EXPECT_EQ(h.stage(HybridStage::niches)->runs, static_cast<long>(r.candidates.size()));
  EXPECT_EQ(h.stage(HybridStage::polish) != nullptr, results_named("ipopt") == 1);
  for (const Result& s : r.stages) {
    if (s.solver == "ga") {
      EXPECT_EQ(h.stage(HybridStage::ga)->best, s.f);
    }
  }
  const nlohmann::ordered_json j = solution_json(p, "paper-obstacle", "hybrid", o.seed, r);
  ASSERT_TRUE(j.contains("hybrid"));
  ASSERT_EQ(j["hybrid"]["stages"].size(), h.stages.size());
  for (size_t k = 0; k < h.stages.size(); ++k) {
    EXPECT_EQ(j["hybrid"]["stages"][k]["stage"], to_string(h.stages[k].stage));
    EXPECT_EQ(j["hybrid"]["stages"][k]["calls"], h.stages[k].calls);
  }
}

// The hybrid's cost cap (cost_cap, in fitness-equivalents per call of the
// budget): the oracle is the cost of the run's calls by kind at the nominal
// weights, computed here (fitness and smooth-value calls 1, a derivative call
// 2 + 0.1 x genes). A cap far above a run's cost is the run itself, bit for
// bit; a cap under it stops the SLSQP runs, and the bound follows from the
// rule by hand: when the cap stops them, the cost so far, the calls they may
// still make at the derivative's cost, and the polish's share at the mean of
// the two kinds' costs are at most the cap; the polish and the exact rounds
// then make at most that share's calls (each at most the derivative's cost),
// so the whole run costs at most cap + share x (w - 1) / 2, beside the few
// calls by which Ipopt may pass its budget (the 50 of ReachesTheBestKnownBasins).
TEST(Hybrid, CostCapStopsTheLocalRunsWithinItsNominalCost) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  const RunOptions o = one_thread_run(6000);
  const double w = 2 + 0.1 * p.dimension();
  auto nominal = [&](const CallCounts& c) {
    return static_cast<double>(c.fitness + c.penalized + c.smooth_value) +
           w * static_cast<double>(c.smooth_derivatives);
  };
  auto per_call = [&](double cost) { return std::to_string(cost / o.budget); };
  const Result open = hybrid_with(p, o, {{"cost_cap", "0"}});
  const double cost = nominal(open.calls);
  EXPECT_EQ(record_of(open).capped_at, -1);

  const Result above = hybrid_with(p, o, {{"cost_cap", per_call(10 * cost)}});
  EXPECT_EQ(above.x, open.x);
  EXPECT_EQ(above.calls, open.calls);

  const double cap = 0.8 * cost, share = 0.1 * o.budget;
  const Result capped = hybrid_with(p, o, {{"cost_cap", per_call(cap)}});
  const HybridRecord& cr = record_of(capped);
  EXPECT_GE(cr.capped_at, 0);
  ASSERT_NE(cr.stage(HybridStage::hops), nullptr);
  EXPECT_EQ(cr.stage(HybridStage::hops)->stopped, StageStop::cost_cap);
  EXPECT_LE(nominal(capped.calls), cap + share * (w - 1) / 2 + 50 * w);
  EXPECT_LT(nominal(capped.calls), cost);
  EXPECT_LT(capped.calls.total(), open.calls.total());
  // Its polish and exact rounds still run: the answer is verified.
  EXPECT_TRUE(p.verify(capped.x.data()).feasible) << capped.message;
  EXPECT_TRUE(std::isfinite(capped.f));
  std::printf("cost cap: uncapped %.0f, cap %.0f, capped %.0f (f %.4f against %.4f)\n", cost, cap,
              nominal(capped.calls), capped.f, open.f);
}
