// Helpers shared by the tests that write files.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace armplan::testing_util {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The per-process temporary folders of a test program, removed when it
// exits (set ARMPLAN_KEEP_TEST_FILES=1 to keep them for a look).
class TempRoots {
 public:
  std::filesystem::path get(const std::string& suite) {
    const auto p = std::filesystem::temp_directory_path() /
                   ("armplan-" + suite + "-" + std::to_string(::getpid()));
    std::lock_guard lock(mutex_);
    bool known = false;
    for (const auto& r : roots_) known = known || r == p;
    if (!known) roots_.push_back(p);
    return p;
  }
  ~TempRoots() {
    if (std::getenv("ARMPLAN_KEEP_TEST_FILES")) return;
    std::error_code ec;
    for (const auto& r : roots_) std::filesystem::remove_all(r, ec);
  }

 private:
  std::mutex mutex_;
  std::vector<std::filesystem::path> roots_;
};
inline std::filesystem::path temp_root(const std::string& suite) {
  static TempRoots roots;
  return roots.get(suite);
}

// An empty path below a per-process temporary folder named after the test.
inline std::filesystem::path fresh_path(const std::string& suite, const std::string& name) {
  const auto p = temp_root(suite) / name;
  std::filesystem::remove_all(p);
  return p;
}

// How much slower than a plain build this one runs: ARMPLAN_TEST_TIME_SCALE
// (scripts/run.sh asan sets it for the sanitizer build; default 1). Tests
// whose outcome depends on a run finishing within a time limit scale it.
inline double time_scale() {
  const char* s = std::getenv("ARMPLAN_TEST_TIME_SCALE");
  const double v = s ? std::atof(s) : 1.0;
  return v >= 1 ? v : 1.0;
}

}  // namespace armplan::testing_util
