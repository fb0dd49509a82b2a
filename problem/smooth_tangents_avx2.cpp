// The smooth form's derivative kernel for AVX2; this file alone is compiled
// with its flags (problem/CMakeLists.txt), contraction off: the same bits as
// the baseline kernel.
#define ARMPLAN_TANGENTS_TU avx2_kernel
#define ARMPLAN_TANGENTS_LANES 12
#include "problem/smooth_tangents_impl.hpp"

namespace armplan::tangents {

void run_avx2(const Input& in, double* gradient, double* jacobian) {
  ARMPLAN_TANGENTS_TU::run(in, gradient, jacobian);
}

}  // namespace armplan::tangents
