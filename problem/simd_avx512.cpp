// The SIMD fitness kernel for AVX-512 (8 lanes); this file alone is compiled
// with -mavx512f -mavx512dq -mavx512cd -mavx512bw -mavx512vl -mfma
// (problem/CMakeLists.txt).
#include "problem/simd_fitness_impl.hpp"

namespace armplan::simd {

void scores_avx512(const TrajectoryProblem& problem, const double* const* xs, int count,
                   Score* out) {
  detail::scores<xsimd::avx512bw>(problem, xs, count, out);
}

}  // namespace armplan::simd
