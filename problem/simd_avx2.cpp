// The SIMD fitness kernel for AVX2 + FMA (4 lanes); this file alone is
// compiled with -mavx2 -mfma (problem/CMakeLists.txt).
#include "problem/simd_fitness_impl.hpp"

namespace armplan::simd {

void scores_avx2(const TrajectoryProblem& problem, const double* const* xs, int count,
                 Score* out) {
  detail::scores<xsimd::fma3<xsimd::avx2>>(problem, xs, count, out);
}

}  // namespace armplan::simd
