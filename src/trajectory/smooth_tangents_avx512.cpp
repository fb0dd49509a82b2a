// The smooth form's derivative kernel for AVX512; this file alone is compiled
// with its flags (src/trajectory/CMakeLists.txt), contraction off: the same bits as
// the baseline kernel.
// Passes of 9 directions in 16 lanes (ARMPLAN_TANGENTS_LANES), of 16 and
// of 24, in registers of 64 bytes (ARMPLAN_TANGENTS_VECTOR;
// smooth_tangents_impl.hpp).
#define ARMPLAN_TANGENTS_LANES 16
#define ARMPLAN_TANGENTS_VECTOR 64
#define ARMPLAN_TANGENTS_TU avx512_kernel
#include "trajectory/smooth_tangents_impl.hpp"

namespace armplan::tangents {

void run_avx512(const Input& in, double* gradient, double* jacobian) {
  switch (in.stride) {
    case 9: avx512_kernel::run_width<9>(in, gradient, jacobian); return;
    case 16: avx512_kernel::run_width<16>(in, gradient, jacobian); return;
    default: avx512_kernel::run_width<24>(in, gradient, jacobian); return;
  }
}

}  // namespace armplan::tangents
