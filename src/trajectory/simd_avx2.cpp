// The SIMD fitness kernel for AVX2 + FMA (4 lanes); this file alone is
// compiled with -mavx2 -mfma (src/trajectory/CMakeLists.txt).
// Every symbol of this file's kernel and of xsimd in namespaces of its own
// (simd_fitness_impl.hpp says why).
#define ARMPLAN_SIMD_TU avx2_kernel
#define xsimd xsimd_avx2
#include "trajectory/simd_fitness_impl.hpp"

namespace armplan::simd {

void scores_avx2(const TrajectoryProblem& problem, const double* const* xs, int count,
                 Score* out) {
  ARMPLAN_SIMD_TU::detail::scores<xsimd::fma3<xsimd::avx2>>(problem, xs, count, out);
}

}  // namespace armplan::simd
