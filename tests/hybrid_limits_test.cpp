// The hybrid's last stages, which keep the limits themselves: starts and
// answers slowed into the torque limits, the tightened solve, an earlier
// answer within the limits kept or weighed, each against a scan of the
// dense grid written here (hybrid_util.hpp).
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

// The hybrid's last step (max_retime): where its exact rounds leave the
// answer over a torque limit by less than the dense check's tolerance, the
// answer is that point's path slowed by within_limits' factor, bit for bit,
// and keeps every limit on the dense grid (scanned here); its fitness rises
// by exactly (alpha - 1) t_T. arms/n3/1, seed 1, budget 6,000: its answer
// without the step (and without steps 7 and 8, which would replace it) is
// over by about 1e-4 (the premise, checked).
TEST(Hybrid, AnswerOverATorqueLimitIsSlowedUntilItKeepsIt) {
  const TrajectoryProblem p(suite_instance("arms/n3/1"));
  const RunOptions o = one_thread_run(6000);
  auto peak = [&](const std::vector<double>& x) { return dense_peak(p, x); };
  const Result before =
      hybrid_with(p, o, {{"max_retime", "1"}, {"tighten", "0"}, {"fallback_within", "0"}});
  ASSERT_GT(peak(before.x), 1.0 + 1e-6) << "the premise: over a limit; " << before.message;
  ASSERT_TRUE(p.verify(before.x.data()).feasible);
  const Result r = hybrid_with(p, o, {});
  const Retimable::Retimed slower = p.within_limits(before.x.data(), 1.01);
  ASSERT_FALSE(slower.x.empty());
  EXPECT_EQ(r.x, slower.x) << r.message;
  EXPECT_LE(peak(r.x), 1.0);
  EXPECT_TRUE(p.verify(r.x.data()).feasible);
  EXPECT_EQ(record_of(r).retime_alpha, slower.alpha);
  EXPECT_EQ(record_of(before).retime_alpha, 1.0);
  EXPECT_EQ(r.calls.total(), before.calls.total());  // the step calls nothing
  const Criteria a = p.criteria(before.x.data()), b = p.criteria(r.x.data());
  EXPECT_NEAR(b.fitness - a.fitness, (slower.alpha - 1) * a.t_T, 1e-9);
}

// Step 7: an answer over a torque limit that no slowing brings under it
// (payload/x2/1, seed 1, budget 4,000: with the step off, and step 8 off,
// which would replace it, the answer is over
// by about 1e-5 and within_limits finds no factor, the premise, checked;
// gravity holds its peak) is solved once more by SLSQP's exact rounds on the
// tightened view (SemiInfinite::tightened). The answer keeps every limit on the
// dense grid (scanned here), is verified, is that last stage's, whose calls
// are all the calls it adds, and its fitness is within 1e-4 relative of the
// answer before (the limits move by 3e-5).
TEST(Hybrid, AnswerThatNoSlowingKeepsIsSolvedWithTighterLimits) {
  const TrajectoryProblem p(suite_instance("payload/x2/1"));
  const RunOptions o = one_thread_run(4000);
  auto peak = [&](const std::vector<double>& x) { return dense_peak(p, x); };
  const Result before = hybrid_with(p, o, {{"tighten", "0"}, {"fallback_within", "0"}});
  ASSERT_GT(peak(before.x), 1.0 + 1e-6) << "the premise: over a limit; " << before.message;
  ASSERT_TRUE(p.verify(before.x.data()).feasible);
  ASSERT_TRUE(p.within_limits(before.x.data(), 1.01).x.empty()) << "the premise: no slowing keeps it";
  const Result r = hybrid_with(p, o, {});
  EXPECT_LE(peak(r.x), 1.0) << r.message;
  EXPECT_TRUE(p.verify(r.x.data()).feasible);
  const StageRecord* tighten = record_of(r).stage(HybridStage::tighten);
  ASSERT_NE(tighten, nullptr);
  EXPECT_EQ(tighten->stopped, StageStop::done);
  EXPECT_EQ(tighten->calls, r.stages.back().calls.total());
  EXPECT_EQ(record_of(before).stage(HybridStage::tighten), nullptr);
  ASSERT_EQ(r.stages.size(), before.stages.size() + 1);
  EXPECT_EQ(r.x, r.stages.back().x);
  EXPECT_EQ(r.calls.total() - before.calls.total(), r.stages.back().calls.total());
  EXPECT_LE(r.calls.total(), o.budget);
  const double fa = p.criteria(before.x.data()).fitness, fb = p.criteria(r.x.data()).fitness;
  EXPECT_NEAR(fb, fa, 1e-4 * fa);
}

// Step 2's starts over a torque limit (retime_starts): the start is first
// the same path traversed slower, just enough to keep the limits, and SLSQP
// starts from there. paper/free, seed 1, budget 2,000, the GA given the
// suite's reference point (the best verified run of all suite benches, 1 +
// 2.8e-4 over a limit on the dense grid: the premise, checked) and no other
// global stage: the GA keeps that point (checked), so it is the first start.
// The test's own oracle for the slowed start: the genes scaled by hand (via
// velocities / alpha, segment times x alpha), every limit kept on the dense
// grid (scanned here) and kept by no factor 1e-6 smaller. The first SLSQP
// answer is SLSQP's own from that start (run here with the hybrid's options),
// and from the point itself with the step off; the slowed start is an
// answer, so the run's is no worse.
TEST(Hybrid, StartOverATorqueLimitIsSlowedIntoTheLimitsFirst) {
  const std::string instance = "paper/free";
  const TrajectoryProblem p(suite_instance(instance));
  const std::vector<double> x0 = suite_reference_entry(instance).x;
  ASSERT_GT(dense_peak(p, x0), 1.0 + 1e-4) << "the premise: the start is over a limit";
  ASSERT_TRUE(p.verify(x0.data()).feasible);
  RunOptions o = one_thread_run(2000);
  o.x0 = x0;
  const std::map<std::string, std::string> alone = {{"cmaes_share", "0"}};
  const Result on = hybrid_with(p, o, alone);
  auto off_params = alone;
  off_params.emplace("retime_starts", "0");
  const Result off = hybrid_with(p, o, off_params);
  ASSERT_EQ(on.stages.at(0).solver, "ga");
  ASSERT_EQ(on.stages[0].x, x0) << "the premise: the GA keeps its start";

  const Retimable::Retimed w = p.within_limits(x0.data(), 1.01);
  ASSERT_EQ(w.x.size(), x0.size());
  ASSERT_GT(w.alpha, 1.0);
  const Layout L = layout_of(p.scenario());
  for (int i = 0; i < p.dimension(); ++i) {
    const double by_hand = i >= L.times()        ? x0[i] * w.alpha
                           : i >= L.velocities() ? x0[i] / w.alpha
                                                 : x0[i];
    EXPECT_NEAR(w.x[i], by_hand, 1e-12 * std::max(1.0, std::abs(by_hand))) << "gene " << i;
  }
  EXPECT_LE(dense_peak(p, w.x), 1.0);
  EXPECT_TRUE(p.verify(w.x.data()).feasible);
  EXPECT_GT(dense_peak(p, p.time_scaled(x0.data(), w.alpha - 1e-6)), 1.0) << "not the smallest";

  auto slsqp_from = [&](const std::vector<double>& start) {
    RunOptions so;
    so.x0 = start;
    so.exact_limits = false;  // the hybrid's screening runs (its polish has them)
    so.threads = 1;
    so.budget = 400;  // local_budget
    so.seed = derive_seed(o.seed, SeedStream::local, 1);
    return default_registry().create("nlopt:LD_SLSQP")->minimize(p, so);
  };
  ASSERT_FALSE(on.candidates.empty());
  ASSERT_FALSE(off.candidates.empty());
  EXPECT_EQ(on.candidates[0], slsqp_from(w.x).x);
  EXPECT_EQ(off.candidates[0], slsqp_from(x0).x);
  EXPECT_GE(record_of(on).slowed_starts, 1);
  EXPECT_EQ(record_of(off).slowed_starts, 0);
  EXPECT_LE(on.f, p.criteria(w.x.data()).fitness) << on.message;
  EXPECT_LE(on.calls.total(), o.budget + 50);  // the polish's last iteration may overrun
}

// Step 5b (keep_within): with exact limits, an answer of an earlier stage
// that keeps every limit on the dense grid is the run's when the exact
// rounds end above it. paper/free, seed 1, budget 2,000: the GA is given
// the suite's reference point slowed into the limits (within_limits; the
// test checks the limits by its own scan, and that the GA keeps the point);
// with the step off the exact rounds end above it (the premise, checked),
// by default the answer is that point or a better one, verified and within
// the limits (scanned here).
TEST(Hybrid, AnswerWithinTheLimitsOfAnEarlierStageIsKept) {
  const std::string instance = "paper/free";
  const TrajectoryProblem p(suite_instance(instance));
  const std::vector<double> ref = suite_reference_entry(instance).x;
  const std::vector<double> slowed = p.within_limits(ref.data(), 1.01).x;
  ASSERT_EQ(slowed.size(), ref.size());
  ASSERT_LE(dense_peak(p, slowed), 1.0);
  ASSERT_TRUE(p.verify(slowed.data()).feasible);
  const double f0 = p.criteria(slowed.data()).fitness;
  RunOptions o = one_thread_run(6000);
  o.x0 = ref;
  const Result off = hybrid_with(p, o, {{"cmaes_share", "0"}, {"keep_within", "0"}});
  ASSERT_EQ(off.stages.at(0).solver, "ga");
  ASSERT_EQ(off.stages[0].x, ref) << "the premise: the GA keeps its start";
  ASSERT_GT(off.f, f0) << "the premise: the exact rounds end above it; " << off.message;
  const Result on = hybrid_with(p, o, {{"cmaes_share", "0"}});
  EXPECT_LE(on.f, f0) << on.message;
  EXPECT_LE(dense_peak(p, on.x), 1.0);
  EXPECT_TRUE(p.verify(on.x.data()).feasible);
  EXPECT_NEAR(on.f, p.criteria(on.x.data()).fitness, 1e-12 * on.f);
  ASSERT_NE(record_of(on).stage(HybridStage::keep_within), nullptr);
  EXPECT_EQ(record_of(on).kept_f, on.f);
  EXPECT_GT(record_of(on).replaced_f, on.f);
  EXPECT_EQ(record_of(off).stage(HybridStage::keep_within), nullptr);
  EXPECT_LE(on.calls.total(), o.budget);
}

// Step 8: where the answer still exceeds a torque limit on the dense grid
// after steps 6 and 7, the best answer of an earlier stage that keeps every
// limit is the run's if its fitness is at most `fallback_within` (1%) higher.
// The case built here: payload/x2/1, seed 1, budget 4,000, with step 7 off
// (tighten=0) stands for a step 7 that found no budget left (payload/x2/3
// seed 4 of the suite bench at 19,000, docs/hybrid.md): the answer is over
// a limit and no slowing keeps it (the premise, checked with
// fallback_within=0), and the best answer within the limits among the
// stages' and the SLSQP niches' (by this test's own scan) is far higher.
// By default the answer stays; with fallback_within=1 (100%) it is that
// one: verified, within the limits, no worse than any of them. No call is
// added either way.
TEST(Hybrid, AnswerOverALimitThatNothingKeepsGivesWayToAnEarlierOneWithin) {
  const TrajectoryProblem p(suite_instance("payload/x2/1"));
  const RunOptions o = one_thread_run(4000);
  const Result off = hybrid_with(p, o, {{"tighten", "0"}, {"fallback_within", "0"}});
  ASSERT_GT(dense_peak(p, off.x), 1.0 + 1e-6) << "the premise: over a limit; " << off.message;
  ASSERT_TRUE(p.verify(off.x.data()).feasible);
  ASSERT_TRUE(p.within_limits(off.x.data(), 1.01).x.empty()) << "the premise: no slowing keeps it";
  // The best recorded answer within the limits, by this test's scan.
  std::vector<std::vector<double>> answers = off.candidates;
  for (const Result& s : off.stages) answers.push_back(s.x);
  double best_within = INFINITY;
  for (const std::vector<double>& x : answers)
    if (x.size() == off.x.size() && dense_peak(p, x) <= 1.0 && p.verify(x.data()).feasible)
      best_within = std::min(best_within, p.criteria(x.data()).fitness);
  ASSERT_TRUE(std::isfinite(best_within)) << "the premise: one within the limits";
  ASSERT_GT(best_within, 1.01 * off.f) << "the premise: more than 1% higher";

  const Result by_default = hybrid_with(p, o, {{"tighten", "0"}});
  EXPECT_EQ(by_default.x, off.x);
  const StageRecord* declined = record_of(by_default).stage(HybridStage::fallback);
  ASSERT_NE(declined, nullptr);
  EXPECT_EQ(declined->stopped, StageStop::declined);
  EXPECT_NEAR(record_of(by_default).kept_f, best_within, 1e-12 * best_within);
  EXPECT_EQ(record_of(by_default).fallback_answer_f, off.f);
  EXPECT_EQ(by_default.calls.total(), off.calls.total());

  const Result r = hybrid_with(p, o, {{"tighten", "0"}, {"fallback_within", "1"}});
  EXPECT_LE(dense_peak(p, r.x), 1.0) << r.message;
  EXPECT_TRUE(p.verify(r.x.data()).feasible);
  EXPECT_NEAR(r.f, p.criteria(r.x.data()).fitness, 1e-12 * r.f);
  EXPECT_LE(r.f, best_within);
  EXPECT_GT(r.f, off.f);
  const StageRecord* taken = record_of(r).stage(HybridStage::fallback);
  ASSERT_NE(taken, nullptr);
  EXPECT_EQ(taken->stopped, StageStop::done);
  EXPECT_EQ(taken->best, r.f);
  EXPECT_EQ(r.calls.total(), off.calls.total());
}
