// The smooth form's derivative kernel for baseline x86-64, and the choice of
// kernel (smooth_tangents.hpp).
#define ARMPLAN_TANGENTS_TU baseline_kernel
#define ARMPLAN_TANGENTS_LANES 10
#include "problem/smooth_tangents_impl.hpp"

namespace armplan::tangents {

void run_baseline(const Input& in, double* gradient, double* jacobian) {
  ARMPLAN_TANGENTS_TU::run(in, gradient, jacobian);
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
