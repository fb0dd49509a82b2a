// A bench folder's files beside its records, for the runner and the readers.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "armplan/bench/bench.hpp"

namespace armplan::bench {

// The files of a bench folder, its inputs and the bench's own outputs (names
// inside it): what report, plot and export never write.
std::vector<std::string> folder_files();

// DIR/cost_weights.json, every entry checked; none if there is no file.
std::map<std::string, CostWeights> load_cost_weights(const std::filesystem::path& path);

}  // namespace armplan::bench
