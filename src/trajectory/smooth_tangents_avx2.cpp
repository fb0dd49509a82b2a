// The smooth form's derivative kernel for AVX2; this file alone is compiled
// with its flags (src/trajectory/CMakeLists.txt), contraction off: the same bits as
// the baseline kernel.
// Passes of 9 directions in 12 lanes (ARMPLAN_TANGENTS_LANES), of 16 and
// of 24, in registers of 32 bytes (ARMPLAN_TANGENTS_VECTOR;
// smooth_tangents_impl.hpp).
#define ARMPLAN_TANGENTS_LANES 12
#define ARMPLAN_TANGENTS_VECTOR 32
#define ARMPLAN_TANGENTS_TU avx2_kernel
#include "trajectory/smooth_tangents_impl.hpp"

namespace armplan::tangents {

void run_avx2(const Input& in, double* gradient, double* jacobian) {
  switch (in.stride) {
    case 9: avx2_kernel::run_width<9>(in, gradient, jacobian); return;
    case 16: avx2_kernel::run_width<16>(in, gradient, jacobian); return;
    default: avx2_kernel::run_width<24>(in, gradient, jacobian); return;
  }
}

}  // namespace armplan::tangents
