// The SIMD fitness kernel for AVX-512 (8 lanes); this file alone is compiled
// with -mavx512f -mavx512dq -mavx512cd -mavx512bw -mavx512vl -mfma
// (src/trajectory/CMakeLists.txt).
// Every symbol of this file's kernel and of xsimd in namespaces of its own
// (simd_fitness_impl.hpp says why).
#define ARMPLAN_SIMD_TU avx512_kernel
#define xsimd xsimd_avx512
#include "trajectory/simd_fitness_impl.hpp"

namespace armplan::simd {

void scores_avx512(const TrajectoryProblem& problem, const double* const* xs, int count,
                   Score* out) {
  ARMPLAN_SIMD_TU::detail::scores<xsimd::avx512bw>(problem, xs, count, out);
}

}  // namespace armplan::simd
