// Running the armplan command from a test, and an error's shape.
#pragma once

#include <gtest/gtest.h>
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/trajectory/scenario.hpp"
#include "test_util.hpp"
#include <nlohmann/json.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace armplan::testing_util {
namespace fs = std::filesystem;

struct CmdRun {
  int code;
  std::string out, err;
};

inline CmdRun run_armplan_in(const std::string& prefix, const std::string& args);
inline CmdRun run_armplan(const std::string& args) { return run_armplan_in("", args); }

inline CmdRun run_armplan_in(const std::string& prefix, const std::string& args) {
  static int counter = 0;
  const fs::path dir = armplan::testing_util::temp_root("cli");
  fs::create_directories(dir);
  const std::string n = std::to_string(counter++);
  fs::path o = dir / "o", e = dir / "e";
  o += n;
  e += n;
  const std::string cmd =
      prefix + std::string(ARMPLAN_EXE) + " " + args + " >" + o.string() + " 2>" + e.string();
  const int status = std::system(cmd.c_str());
  return {WEXITSTATUS(status), slurp(o), slurp(e)};
}

inline int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

inline void expect_clean_error(const CmdRun& r, const std::string& needle, const fs::path& out) {
  EXPECT_NE(r.code, 0) << needle;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "partial output left in " << out;
}

}  // namespace armplan::testing_util
