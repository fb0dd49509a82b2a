// The smooth form's derivative kernel for AVX2; this file alone is compiled
// with its flags (problem/CMakeLists.txt), contraction off: the same bits as
// the baseline kernel.
// Passes of 9 and 16 directions (ARMPLAN_TANGENTS_LANES: 9's padding),
// then passes of 24 with the lane loops unrolled (smooth_tangents_impl.hpp).
#define ARMPLAN_TANGENTS_LANES 12
#define ARMPLAN_TANGENTS_TU avx2_kernel
#define ARMPLAN_TANGENTS_UNROLL 0
#include "problem/smooth_tangents_impl.hpp"
#undef ARMPLAN_TANGENTS_TU
#undef ARMPLAN_TANGENTS_UNROLL
#define ARMPLAN_TANGENTS_TU avx2_wide
#define ARMPLAN_TANGENTS_UNROLL 1
#include "problem/smooth_tangents_impl.hpp"

namespace armplan::tangents {

void run_avx2(const Input& in, double* gradient, double* jacobian) {
  switch (in.stride) {
    case 9: avx2_kernel::run_width<9>(in, gradient, jacobian); return;
    case 16: avx2_kernel::run_width<16>(in, gradient, jacobian); return;
    default: avx2_wide::run_width<24>(in, gradient, jacobian); return;
  }
}

}  // namespace armplan::tangents
