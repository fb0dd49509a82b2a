// The project's random number generator: std::mt19937_64 with fixed,
// portable mappings to uniform reals and integers (the <random>
// distributions are implementation-defined), so a seed gives the same run on
// every standard library.
#pragma once

#include <cstdint>
#include <random>

namespace armplan {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n >= 1 (Lemire's multiply-shift, no modulo bias
  // worth measuring for the small n used here).
  std::uint64_t below(std::uint64_t n) {
    return static_cast<std::uint64_t>((static_cast<unsigned __int128>(engine_()) * n) >> 64);
  }
  std::uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace armplan
