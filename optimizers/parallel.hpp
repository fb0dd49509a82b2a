#pragma once

#include <vector>

#include "problem/problem.hpp"

namespace armplan {

// Paper fitness of every point, on `threads` threads (OpenMP). Results are in
// input order, so the outcome does not depend on the thread count.
std::vector<double> evaluate_fitness_batch(const Problem& problem,
                                           const std::vector<std::vector<double>>& xs,
                                           int threads);

// Number of hardware threads (at least 1).
int hardware_threads();

}  // namespace armplan
