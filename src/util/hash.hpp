// FNV-1a, 64 bits: seeds derived from names (suite instances, bootstrap
// streams) and the fingerprints of suites/*.yaml.
#pragma once

#include <cstdint>
#include <string_view>

namespace armplan {

inline std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace armplan
