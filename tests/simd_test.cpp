// The SIMD fitness kernels (src/trajectory/simd_fitness.hpp) against the scalar
// criteria (the oracle: TrajectoryProblem::criteria, point by point) on
// random chromosomes of every shipped scenario and of one instance of every
// (family, parameter) of the suite: the same fitness to 1e-12 relative, the
// same infinities and the same feasibility; for each kernel the CPU has, with
// full and partial lanes; and fitness_batch's simd kernel counted and logged
// as the exact one.
#include "trajectory/simd_fitness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "armplan/core/evaluation_log.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

using namespace armplan;

namespace {

std::vector<std::string> scenarios() {
  std::vector<std::string> out = {"paper-free", "paper-obstacle",
                                  std::string(ARMPLAN_SOURCE_DIR) + "/scenarios/two-link.yaml"};
  for (const char* id : {"obstacles/k1/1", "obstacles/k2/2", "obstacles/k3/3", "arms/n2/1",
                         "arms/n3/2", "arms/n4/3", "arms/n5/4", "via/m1-free/1", "via/m2-free/2",
                         "via/m3-obstacle/3", "via/m2-obstacle/1", "payload/x1/1", "payload/x2/2",
                         "payload/x3/5"})
    out.push_back(id);
  return out;
}

// 40 points of finite fitness (uniform draws, kept when finite) and 24 of any.
std::vector<std::vector<double>> points(const TrajectoryProblem& p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> finite, any;
  for (int tries = 0; tries < 20000 && (finite.size() < 40 || any.size() < 24); ++tries) {
    std::vector<double> x(p.dimension());
    for (int i = 0; i < p.dimension(); ++i)
      x[i] = std::uniform_real_distribution<double>(p.lower()[i], p.upper()[i])(rng);
    if (std::isfinite(p.criteria(x.data()).fitness) && finite.size() < 40)
      finite.push_back(x);
    else if (any.size() < 24)
      any.push_back(x);
  }
  finite.insert(finite.end(), any.begin(), any.end());
  return finite;
}

std::vector<simd::Arch> arches() {
  std::vector<simd::Arch> out = {simd::Arch::none};
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) out.push_back(simd::Arch::avx2);
  if (simd::best_arch() == simd::Arch::avx512) out.push_back(simd::Arch::avx512);
  return out;
}

}  // namespace

TEST(Simd, KernelsAgreeWithTheScalarCriteriaOnEveryScenario) {
  ASSERT_GE(arches().size(), 2u) << "this CPU has no AVX2: only the scalar fallback is tested";
  int finite_compared = 0;
  for (const std::string& name : scenarios()) {
    const TrajectoryProblem p(resolve_scenario(name));
    const auto xs = points(p, 17);
    for (const simd::Arch arch : arches()) {
      const int lanes = simd::lanes(arch);
      // Chunks of lanes, then a partial one (count 1 .. lanes - 1).
      for (size_t first = 0; first < xs.size();) {
        const int m = static_cast<int>(std::min<size_t>(
            first + lanes <= xs.size() - 3 ? lanes : 1 + first % lanes, xs.size() - first));
        const double* ptrs[8];
        Score got[8];
        for (int l = 0; l < m; ++l) ptrs[l] = xs[first + l].data();
        simd::scores(p, arch, ptrs, m, got);
        for (int l = 0; l < m; ++l) {
          const Criteria c = p.criteria(ptrs[l]);
          const bool feasible = std::isfinite(c.fitness) && !c.torque_over;
          SCOPED_TRACE(name + ", " + simd::to_string(arch) + ", point " + std::to_string(first + l));
          EXPECT_EQ(got[l].feasible, feasible);
          if (std::isfinite(c.fitness)) {
            EXPECT_NEAR(got[l].fitness, c.fitness, 1e-12 * std::abs(c.fitness));
            ++finite_compared;
          } else {
            EXPECT_EQ(got[l].fitness, c.fitness);
          }
        }
        first += static_cast<size_t>(m);
      }
    }
  }
  EXPECT_GT(finite_compared, 1000);
}

TEST(Simd, FitnessBatchCountsAndLogsTheSame) {
  const TrajectoryProblem p(resolve_scenario("paper-obstacle"));
  const auto xs = points(p, 5);  // 64 points: 8 full AVX-512 lanes, or 16 of AVX2
  std::vector<std::vector<double>> odd(xs.begin(), xs.begin() + 61);  // and a partial one
  for (const int threads : {1, 2}) {
    EvaluationLog exact_log, simd_log;
    std::vector<double> exact, fast;
    {
      LogScope scope(p, exact_log);
      exact = p.fitness_batch(odd, threads);
    }
    const EvalCounts before = p.counts();
    {
      LogScope scope(p, simd_log);
      fast = p.fitness_batch(odd, threads, Problem::BatchKernel::simd);
    }
    EXPECT_EQ((p.counts() - before).fitness, 61);
    exact_log.finalize();
    simd_log.finalize();
    ASSERT_EQ(simd_log.size(), 61);
    const auto a = exact_log.calls(), b = simd_log.calls();
    for (size_t k = 0; k < odd.size(); ++k) {
      EXPECT_EQ(b[k].kind, CallKind::fitness);
      EXPECT_EQ(b[k].score.feasible, a[k].score.feasible) << k;
      if (std::isfinite(exact[k]))
        EXPECT_NEAR(fast[k], exact[k], 1e-12 * std::abs(exact[k])) << k;
      else
        EXPECT_EQ(fast[k], exact[k]) << k;
      EXPECT_EQ(b[k].score.fitness, fast[k]);
    }
  }
}
