// The smooth form's derivative kernel for baseline x86-64, and the choice of
// kernel (smooth_tangents.hpp).
// Passes of 9 and 16 directions (ARMPLAN_TANGENTS_LANES: 9's padding),
// then passes of 24 with the lane loops unrolled (smooth_tangents_impl.hpp).
#define ARMPLAN_TANGENTS_LANES 10
#define ARMPLAN_TANGENTS_TU baseline_kernel
#define ARMPLAN_TANGENTS_UNROLL 0
#include "problem/smooth_tangents_impl.hpp"
#undef ARMPLAN_TANGENTS_TU
#undef ARMPLAN_TANGENTS_UNROLL
#define ARMPLAN_TANGENTS_TU baseline_wide
#define ARMPLAN_TANGENTS_UNROLL 1
#include "problem/smooth_tangents_impl.hpp"

namespace armplan::tangents {

void run_baseline(const Input& in, double* gradient, double* jacobian) {
  switch (in.stride) {
    case 9: baseline_kernel::run_width<9>(in, gradient, jacobian); return;
    case 16: baseline_kernel::run_width<16>(in, gradient, jacobian); return;
    default: baseline_wide::run_width<24>(in, gradient, jacobian); return;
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
