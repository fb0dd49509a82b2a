// Formatting and file helpers of the bench's writers (src/bench/writers.cpp),
// shared with its runner.
#pragma once

#include <filesystem>
#include <string>

namespace armplan::bench {

// Fixed-point text; "-" for NaN, "inf"/"-inf" for infinities.
std::string fmt(double v, int precision);
// A file-name-safe tag of a text: letters, digits and '-' kept, the rest '_'.
std::string file_tag(const std::string& text);
// Writes through a temporary and renames it into place.
void write_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace armplan::bench
