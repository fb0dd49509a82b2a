// The instruction sets of the SIMD kernels: the paper fitness of several
// chromosomes at once and the smooth form's derivatives, chosen at run time
// from what the CPU has (the rest of armplan is built for baseline x86-64).
#pragma once

namespace armplan::simd {

enum class Arch { none, avx2, avx512 };
const char* to_string(Arch a);

// The widest kernel this CPU runs (none: no AVX2 and FMA).
Arch best_arch();
// Lanes of an arch: 8, 4, 1 (none).
int lanes(Arch a);

}  // namespace armplan::simd
