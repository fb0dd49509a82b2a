// The smooth form's derivative kernel for baseline x86-64, and the choice of
// kernel (smooth_tangents.hpp).
// Passes of 9 directions in 10 lanes (ARMPLAN_TANGENTS_LANES), of 16 and
// of 24, in registers of 16 bytes (ARMPLAN_TANGENTS_VECTOR;
// smooth_tangents_impl.hpp).
#define ARMPLAN_TANGENTS_LANES 10
#define ARMPLAN_TANGENTS_VECTOR 16
#define ARMPLAN_TANGENTS_TU baseline_kernel
#include "trajectory/smooth_tangents_impl.hpp"

namespace armplan::tangents {

void run_baseline(const Input& in, double* gradient, double* jacobian) {
  switch (in.stride) {
    case 9: baseline_kernel::run_width<9>(in, gradient, jacobian); return;
    case 16: baseline_kernel::run_width<16>(in, gradient, jacobian); return;
    default: baseline_kernel::run_width<24>(in, gradient, jacobian); return;
  }
}

void run(simd::Arch arch, const Input& in, double* gradient, double* jacobian) {
  switch (arch) {
    case simd::Arch::avx512: run_avx512(in, gradient, jacobian); return;
    case simd::Arch::avx2: run_avx2(in, gradient, jacobian); return;
    case simd::Arch::none: break;
  }
  run_baseline(in, gradient, jacobian);
}

}  // namespace armplan::tangents
