// Helpers shared by the tests that write files.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace armplan::testing_util {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An empty path below a per-process temporary folder named after the test.
inline std::filesystem::path fresh_path(const std::string& suite, const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("armplan-" + suite + "-" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(p);
  return p;
}

}  // namespace armplan::testing_util
