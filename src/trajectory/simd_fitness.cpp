#include "trajectory/simd_fitness.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "armplan/trajectory/trajectory_problem.hpp"

namespace armplan::simd {

const char* to_string(Arch a) {
  switch (a) {
    case Arch::none: return "none";
    case Arch::avx2: return "avx2";
    case Arch::avx512: return "avx512";
  }
  return "none";
}

Arch best_arch() {
  static const Arch arch = [] {
    __builtin_cpu_init();
    // ARMPLAN_SIMD=avx2|none caps the choice (to compare the kernels on one machine).
    const char* cap = std::getenv("ARMPLAN_SIMD");
    const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
                        __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("fma");
    const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    if (cap && std::strcmp(cap, "none") == 0) return Arch::none;
    if (avx512 && !(cap && std::strcmp(cap, "avx2") == 0)) return Arch::avx512;
    if (avx2) return Arch::avx2;
    return Arch::none;
  }();
  return arch;
}

int lanes(Arch a) { return a == Arch::avx512 ? 8 : a == Arch::avx2 ? 4 : 1; }

void scores(const TrajectoryProblem& problem, Arch arch, const double* const* xs, int count,
            Score* out) {
  switch (arch) {
    case Arch::avx512: scores_avx512(problem, xs, count, out); return;
    case Arch::avx2: scores_avx2(problem, xs, count, out); return;
    case Arch::none: break;
  }
  for (int l = 0; l < count; ++l) {
    const Criteria c = problem.criteria(xs[l]);
    out[l] = Score{c.fitness, std::isfinite(c.fitness) && !c.torque_over};
  }
}

}  // namespace armplan::simd
