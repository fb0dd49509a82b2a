// A bench folder's files beside its records, for the runner and the readers.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "armplan/bench/bench.hpp"

namespace armplan::bench {

// DIR/cost_weights.json, every entry checked; none if there is no file.
std::map<std::string, CostWeights> load_cost_weights(const std::filesystem::path& path);

}  // namespace armplan::bench
