// The catalogue of bad inputs (tests/bad-inputs): every scenario file and
// command line in it gives its one expected error line, a non-zero exit and
// no output.
#include <gtest/gtest.h>

#include "armplan/io/scenario_yaml.hpp"
#include "armplan/trajectory/scenario.hpp"

#include "cli_util.hpp"
#include "test_util.hpp"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using armplan::testing_util::slurp;

using namespace armplan::testing_util;

namespace {

std::string trim(const std::string& t) {
  const size_t a = t.find_first_not_of(' '), b = t.find_last_not_of(' ');
  return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

}  // namespace

TEST(BadInputs, ScenarioCatalogue) {
  const fs::path dir = fs::path(ARMPLAN_SOURCE_DIR) / "tests" / "bad-inputs" / "scenarios";
  int cases = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    ++cases;
    const std::string file = e.path().string();
    std::ifstream in(file, std::ios::binary);
    std::string first;
    std::getline(in, first);
    const std::string head = "# expect ";
    ASSERT_EQ(first.rfind(head, 0), 0u) << file << ": no '# expect EXIT: MESSAGE' line";
    const size_t colon = first.find(':', head.size());
    const int code = std::stoi(first.substr(head.size(), colon - head.size()));
    const std::string message = replace_all(first.substr(colon + 2), "{file}", file);
    const fs::path out = fresh("bad-" + e.path().stem().string());
    const CmdRun r =
        run_armplan("solve --scenario " + file + " --solver random --budget 2 --out " + out.string());
    EXPECT_EQ(r.code, code) << file;
    EXPECT_EQ(r.err, message + "\n") << file;
    EXPECT_EQ(r.out, "") << file;
    EXPECT_FALSE(fs::exists(out)) << file << ": partial output";
  }
  EXPECT_GE(cases, 40);
}

TEST(BadInputs, CommandCatalogue) {
  std::ifstream in(fs::path(ARMPLAN_SOURCE_DIR) / "tests" / "bad-inputs" / "commands.txt");
  std::string line;
  int cases = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t a = line.find(" | "), b = line.find(" | ", a + 3);
    ASSERT_NE(b, std::string::npos) << line;
    ++cases;
    const int code = std::stoi(line.substr(0, a));
    const fs::path out = fresh("cmd-" + std::to_string(cases));
    const std::string args = replace_all(trim(line.substr(a + 3, b - a - 3)), "{out}", out.string());
    const CmdRun r = run_armplan(args);
    EXPECT_EQ(r.code, code) << args;
    EXPECT_EQ(r.err, replace_all(line.substr(b + 3), "{out}", out.string()) + "\n") << args;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_FALSE(fs::exists(out)) << args << ": partial output";
  }
  EXPECT_GE(cases, 10);
}

// The catalogue of bad bench folders and outputs (bench-folders.txt): each
// case's set-up breaks a fresh copy of a small bench folder; the command
// gives its one line, its exit status, nothing on stdout, and leaves every
// file of the folder as it was.
TEST(BadInputs, BenchFolderCatalogue) {
  const fs::path good = fresh("catalogue-bench");
  const CmdRun made = run_armplan("bench --scenarios paper-free --solvers random --seeds 1 --budget 200 --out " +
                                  good.string());
  ASSERT_EQ(made.code, 0) << made.err;
  std::ifstream in(fs::path(ARMPLAN_SOURCE_DIR) / "tests" / "bad-inputs" / "bench-folders.txt");
  std::string line;
  int cases = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t a = line.find(" | "), b = line.find(" | ", a + 3), c = line.find(" | ", b + 3);
    ASSERT_NE(c, std::string::npos) << line;
    ++cases;
    const fs::path bench = fresh("catalogue-" + std::to_string(cases));
    fs::copy(good, bench, fs::copy_options::recursive);
    const std::string setup = replace_all(line.substr(a + 3, b - a - 3), "{bench}", bench.string());
    ASSERT_EQ(std::system(setup.c_str()), 0) << setup;
    std::map<std::string, std::string> before;
    for (const auto& e : fs::recursive_directory_iterator(bench))
      if (e.path().filename() != ".armplan.lock")
        before[e.path().string()] = fs::is_regular_file(e.symlink_status()) && e.file_size() < (1 << 20)
                                        ? slurp(e.path()) : "(not read)";
    const std::string args = replace_all(trim(line.substr(b + 3, c - b - 3)), "{bench}", bench.string());
    const CmdRun r = run_armplan_in("timeout 60 ", args);
    EXPECT_EQ(r.code, std::stoi(line.substr(0, a))) << args;
    EXPECT_EQ(r.err, replace_all(line.substr(c + 3), "{bench}", bench.string()) + "\n") << args;
    EXPECT_EQ(r.out, "") << args;
    std::map<std::string, std::string> after;
    for (const auto& e : fs::recursive_directory_iterator(bench))
      if (e.path().filename() != ".armplan.lock")
        after[e.path().string()] = fs::is_regular_file(e.symlink_status()) && e.file_size() < (1 << 20)
                                       ? slurp(e.path()) : "(not read)";
    EXPECT_TRUE(before == after) << args << ": the folder changed";
  }
  EXPECT_GE(cases, 15);
}
