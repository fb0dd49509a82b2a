// The paper fitness of several chromosomes at once, one per lane of a SIMD
// register (xsimd): 8 on AVX-512, 4 on AVX2, chosen at run time from what the
// CPU has (the rest of armplan is built for baseline x86-64). Internal to
// trajectory/: TrajectoryProblem's evaluate_scores, behind
// Problem::fitness_batch(xs, threads, BatchKernel::simd).
//
// The same computation as TrajectoryProblem::criteria, lane by lane in the
// same order (the sampling loop, arm_kernel.hpp's arm_state instantiated for
// a batch, the same reductions), with two differences in the last bits:
// xsimd's sine and cosine for glibc's sincos and sqrt(dx^2 + dy^2) for
// std::hypot. Results agree with the scalar path to about 1e-15 relative
// (tests/simd_test.cpp checks 1e-12 on every shipped scenario and suite
// family), not bit for bit: the scalar path stays the default.
#pragma once

#include <string>

#include "armplan/core/problem.hpp"
#include "armplan/trajectory/simd_arch.hpp"

namespace armplan {

class TrajectoryProblem;

namespace simd {

// Scores of count <= lanes(arch) points. `arch` none: the scalar criteria.
void scores(const TrajectoryProblem& problem, Arch arch, const double* const* xs, int count,
            Score* out);

// The kernels, one per arch, each in a translation unit of its own built
// with that arch's flags (src/trajectory/CMakeLists.txt); called only when the CPU
// has it.
void scores_avx2(const TrajectoryProblem& problem, const double* const* xs, int count,
                 Score* out);
void scores_avx512(const TrajectoryProblem& problem, const double* const* xs, int count,
                   Score* out);

}  // namespace simd
}  // namespace armplan
