// Helpers of the hybrid's tests: its record, the suite's references, a
// scan of the dense grid's torque, the hybrid with settings.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "armplan/bench/references.hpp"
#include "armplan/optimizers/hybrid.hpp"
#include "armplan/solvers/solvers.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

namespace armplan::testing_util {

// The hybrid's record of a run (Result::report).
inline const HybridRecord& record_of(const Result& r) {
  const auto* rec = dynamic_cast<const HybridRecord*>(r.report.get());
  if (!rec) throw std::logic_error("not a hybrid run's result: " + r.solver);
  return *rec;
}

// The suite's reference of an instance, and its fitness
// (suites/armplan-v1-references.json: the best verified run of all suite
// benches, an independent record).
inline bench::Reference suite_reference_entry(const std::string& instance) {
  return bench::load_references(std::string(ARMPLAN_SOURCE_DIR) +
                                "/suites/armplan-v1-references.json")
      .at(instance);
}
inline double suite_reference(const std::string& instance) {
  return suite_reference_entry(instance).fitness;
}


// The largest |tau_i| / tau_i,max of x on p's dense grid, by a scan of its
// dense samples written here (the retiming tests' oracle).
inline double dense_peak(const TrajectoryProblem& p, const std::vector<double>& x) {
  double r = 0;
  for (const Sample& smp : p.dense_samples(x.data()))
    for (int i = 0; i < p.scenario().robot.dof(); ++i)
      r = std::max(r, std::abs(smp.tau[i]) / p.scenario().robot.torque_limits[i]);
  return r;
}
inline RunOptions one_thread_run(long budget) {
  RunOptions o;
  o.seed = 1;
  o.threads = 1;
  o.budget = budget;
  return o;
}
// The hybrid with `params`, and without the collapsed first segment's
// search unless they set it: the retiming tests' premises are seeds of the
// hybrid before that stage, and the steps they test come after it.
inline Result hybrid_with(const TrajectoryProblem& p, const RunOptions& o,
                   std::map<std::string, std::string> params) {
  params.emplace("collapse_share", "0");
  const std::unique_ptr<Optimizer> h = default_registry().create("hybrid");
  h->configure(params);
  return h->minimize(p, o);
}

// With one run of stage 0 (`params` make it so): that run is `first`, bit for
// bit, and the GA has its whole 30% of the budget.
inline void expect_stage0_once(const TrajectoryProblem& p, const RunOptions& o, const Result& first,
                        std::map<std::string, std::string> params) {
  params.emplace("collapse_share", "0.08");
  const Result once = hybrid_with(p, o, params);
  ASSERT_GE(once.stages.size(), 2u);
  EXPECT_EQ(once.stages[0].x, first.x);
  EXPECT_EQ(once.stages[1].solver, "ga");
  EXPECT_EQ(once.stages[1].calls.total(), static_cast<long>(0.3 * o.budget));
}


}  // namespace armplan::testing_util
