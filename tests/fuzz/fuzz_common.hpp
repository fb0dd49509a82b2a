// What every fuzz target checks: the reader either accepts an input or
// refuses it with an InputError (one clear line, exit 2 in the command). Any
// other exception escaping a reader, a crash, a sanitizer report, a hang or a
// broken round trip is a finding: libFuzzer stops and saves the input.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "armplan/trajectory/scenario.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

namespace armplan::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

// Evaluations cost time in proportion to the samples; a fuzz run must stay
// fast per input, so a scenario with many samples is read but not evaluated.
inline bool cheap(const Scenario& s) {
  const long segments = s.via_points + 1L;
  return segments * s.samples_per_segment <= 2000 && segments * s.verify_samples_per_segment <= 20000 &&
         s.obstacles.size() <= 50;
}

// The problem built from an accepted scenario evaluates at the centre of its
// bounds to a number or +inf, never NaN (an accepted scenario is a sound one).
inline void evaluate_centre(const Scenario& s) {
  const TrajectoryProblem p(s);
  std::vector<double> x(p.dimension());
  for (int i = 0; i < p.dimension(); ++i) x[i] = 0.5 * (p.lower()[i] + p.upper()[i]);
  const double f = p.fitness(x.data());
  if (f != f) finding("fitness NaN at the centre of the bounds");
  const Verification v = p.verify(x.data());
  if (v.peak_torque_ratio != v.peak_torque_ratio) finding("verification: peak torque ratio NaN");
}

}  // namespace armplan::fuzz
