// Scenario files: the shipped files equal the built-in scenarios, the YAML
// round trip is exact, and every kind of bad input gives an error naming the
// file, the field and the value.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <numbers>
#include <random>

#include "armplan/io/scenario_yaml.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

using namespace armplan;

namespace {

const std::string kDir = std::string(ARMPLAN_SOURCE_DIR) + "/scenarios/";

void expect_same_problem(const Scenario& a, const Scenario& b) {
  const TrajectoryProblem pa(a), pb(b);
  ASSERT_EQ(pa.dimension(), pb.dimension());
  ASSERT_EQ(pa.num_constraints(), pb.num_constraints());
  EXPECT_EQ(pa.lower(), pb.lower());
  EXPECT_EQ(pa.upper(), pb.upper());
  EXPECT_EQ(a.start_joints, b.start_joints);
  std::mt19937_64 rng(5);
  for (int k = 0; k < 200; ++k) {
    std::vector<double> x(pa.dimension());
    for (int i = 0; i < pa.dimension(); ++i)
      x[i] = std::uniform_real_distribution<double>(pa.lower()[i], pa.upper()[i])(rng);
    const double fa = pa.criteria(x.data()).f_f, fb = pb.criteria(x.data()).f_f;
    if (std::isinf(fa))
      EXPECT_TRUE(std::isinf(fb));
    else
      EXPECT_EQ(fa, fb);
  }
}

std::string base_yaml() {
  return R"(name: t
robot:
  lengths: [1.0, 1.0, 0.5]
  masses: [1.0, 1.0, 0.5]
  torque_limits: [45, 20, 5]
start:
  position: [0.0, 2.3]
  orientation_deg: 80
  elbow: positive
goal:
  position: [-2.0, 0.0]
  elbow: positive
)";
}

// Replaces the first occurrence of `from` in the base file.
std::string edit(const std::string& from, const std::string& to) {
  std::string s = base_yaml();
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

void expect_error(const std::string& yaml, const std::vector<std::string>& parts) {
  try {
    parse_scenario_yaml(yaml, "bad.yaml");
    FAIL() << "no error for:\n" << yaml;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.yaml"), std::string::npos) << m;
    for (const std::string& p : parts) EXPECT_NE(m.find(p), std::string::npos) << m << "\nmissing: " << p;
  }
}

}  // namespace

TEST(Scenario, ShippedFilesEqualBuiltIns) {
  for (const std::string name : {"paper-free", "paper-obstacle"}) {
    const Scenario file = load_scenario_file(kDir + name + ".yaml");
    const Scenario builtin = *builtin_scenario(name);
    EXPECT_EQ(file.name, name);
    EXPECT_EQ(file.obstacles.size(), builtin.obstacles.size());
    expect_same_problem(file, builtin);
  }
  EXPECT_EQ(resolve_scenario("paper-obstacle").obstacles.size(), 1u);
}

TEST(Scenario, YamlRoundTrip) {
  for (const std::string name : {"paper-free", "paper-obstacle", "two-link"}) {
    const Scenario s = resolve_scenario(builtin_scenario(name) ? name : kDir + name + ".yaml");
    const Scenario back = parse_scenario_yaml(scenario_to_yaml(s), "round trip");
    expect_same_problem(s, back);
    EXPECT_EQ(back.via_points, s.via_points);
    EXPECT_EQ(back.clearance_margin, s.clearance_margin);
  }
}

TEST(Scenario, TwoLinkFile) {
  const Scenario s = load_scenario_file(kDir + "two-link.yaml");
  const TrajectoryProblem p(s);
  // 2 via points x 2 joints angles and velocities, no redundancy, 3 times.
  EXPECT_EQ(p.dimension(), 2 * 2 + 2 * 2 + 3);
  EXPECT_EQ(gene_names(s).front(), "q1_1");
  EXPECT_EQ(gene_names(s).back(), "t3");
}

TEST(Scenario, PiExpressions) {
  const Scenario s = parse_scenario_yaml(
      base_yaml() + "bounds:\n  via_velocity: [-3*pi/8, pi/8]\n  via_angle: [-2 * pi, 1.5]\n", "t");
  EXPECT_DOUBLE_EQ(s.via_velocity.lower, -3 * std::numbers::pi / 8);
  EXPECT_DOUBLE_EQ(s.via_velocity.upper, std::numbers::pi / 8);
  EXPECT_DOUBLE_EQ(s.via_angle.lower, -2 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(s.via_angle.upper, 1.5);
}

TEST(Scenario, Errors) {
  expect_error(edit("lengths: [1.0, 1.0, 0.5]", "lengths: [1.0, -1.0, 0.5]"),
               {"robot.lengths[1]", "-1"});
  expect_error(edit("masses: [1.0, 1.0, 0.5]", "masses: [1.0, 0, 0.5]"), {"robot.masses[1]", "0"});
  expect_error(edit("masses: [1.0, 1.0, 0.5]", "masses: [1.0, 1.0]"), {"robot.masses", "got 2"});
  expect_error(edit("torque_limits: [45, 20, 5]", "torque_limits: [45, abc, 5]"),
               {"robot.torque_limits[1]", "'abc'"});
  expect_error(edit("lengths: [1.0, 1.0, 0.5]", "lengths: 3"), {"robot.lengths", "'3'"});
  expect_error(edit("  masses: [1.0, 1.0, 0.5]\n", ""), {"robot.masses", "missing"});
  expect_error(base_yaml() + "colour: red\n", {"colour", "unknown field"});
  expect_error(edit("  elbow: positive\ngoal", "  elbow: up\ngoal"), {"start.elbow", "'up'"});
  expect_error(edit("position: [0.0, 2.3]", "position: [0.0, 3.3]"), {"start", "out of reach", "3.3"});
  expect_error(edit("position: [-2.0, 0.0]", "position: [-4.0, 0.0]"),
               {"goal.position", "out of reach", "-4"});
  expect_error(base_yaml() + "bounds:\n  segment_time: [5, 1]\n",
               {"bounds.segment_time", "5", "1"});
  expect_error(base_yaml() + "bounds:\n  segment_time: [0, 1]\n",
               {"bounds.segment_time", "positive", "0"});
  expect_error(base_yaml() + "via_points: 1.5\n", {"via_points", "1.5"});
  expect_error(base_yaml() + "obstacles:\n  - center: [0, 1]\n    radius: -0.3\n",
               {"obstacles[0].radius", "-0.3"});
  expect_error(base_yaml() + "samples_per_segment: 1\n", {"samples_per_segment", "1"});
  expect_error("name: [unclosed\n", {"malformed YAML", "line"});
  expect_error("", {"empty"});
}

// The limits of include/armplan/trajectory/scenario.hpp (docs/formulation.md, "Limits"): a
// value past one is an error naming the field, the range and the value, at
// load, before any run; so is a key given twice or a key that is not a
// string. The values here are each just past its limit, or the edge cases
// the limit exists for (1e9 samples ran for hours; 1e308 gave inf).
TEST(Scenario, LimitsKeysAndRanges) {
  expect_error(base_yaml() + "samples_per_segment: 100001\n",
               {"samples_per_segment", "2..100000", "100001"});
  expect_error(base_yaml() + "samples_per_segment: 3e9\n", {"samples_per_segment", "2..100000", "3e9"});
  expect_error(base_yaml() + "verification:\n  samples_per_segment: 1000001\n",
               {"verification.samples_per_segment", "2..1000000", "1000001"});
  expect_error(base_yaml() + "via_points: 21\n", {"via_points", "0..20", "21"});
  expect_error(edit("masses: [1.0, 1.0, 0.5]", "masses: [1.0, 1.0, 0.5]\n  gravity: 1e308"),
               {"robot.gravity", "[0, 1000]", "1e+308"});
  expect_error(edit("masses: [1.0, 1.0, 0.5]", "masses: [1.0, 1e7, 0.5]"),
               {"robot.masses[1]", "(0, 1000000] kg", "10000000"});
  expect_error(base_yaml() + "bounds:\n  segment_time: [0.1, 1e308]\n",
               {"bounds.segment_time", "10000 s", "1e+308"});
  expect_error(base_yaml() + "bounds:\n  via_velocity: [-1001, 1]\n",
               {"bounds.via_velocity", "1000 rad/s", "-1001"});
  expect_error(base_yaml() + "verification:\n  torque_tolerance: 1.5\n",
               {"verification.torque_tolerance", "[0, 1]", "1.5"});
  expect_error(base_yaml() + "verification:\n  clearance_tolerance: -0.1\n",
               {"verification.clearance_tolerance", "[0, 1] m", "-0.1"});
  expect_error(base_yaml() + "weights: [1, 2, 2, 1e7]\n", {"weights[3]", "[0, 1000000]", "10000000"});
  std::string many = base_yaml() + "obstacles:\n";
  for (int i = 0; i < 1001; ++i) many += "  - {center: [" + std::to_string(i) + ", 50], radius: 0.1}\n";
  expect_error(many, {"obstacles", "at most 1000", "1001"});
  expect_error(base_yaml() + "obstacles:\n  - {center: [1e5, 0], radius: 1}\n",
               {"obstacles[0].center", "10000 m", "[100000, 0]"});
  expect_error(base_yaml() + "via_points: 1\nvia_points: 2\n", {"via_points", "given twice"});
  expect_error(edit("masses: [1.0, 1.0, 0.5]", "masses: [1.0, 1.0, 0.5]\n  masses: [2, 2, 1]"),
               {"robot.masses", "given twice"});
  expect_error(base_yaml() + "[a, b]: 1\n", {"(top level)", "a key must be a string", "a list"});
  // Impossible at rest: an obstacle over the base, over the arm at its start
  // posture (on its end effector), over every goal posture (on the goal).
  expect_error(base_yaml() + "obstacles:\n  - {center: [0.05, 0], radius: 0.2}\n",
               {"obstacles[0]", "covers the arm's base"});
  expect_error(base_yaml() + "obstacles:\n  - {center: [0, 2.3], radius: 0.05}\n",
               {"obstacles[0]", "start posture passes through it"});
  expect_error(base_yaml() + "obstacles:\n  - {center: [-2, 0], radius: 0.05}\n",
               {"obstacles", "every goal posture"});
  // The limits themselves are accepted.
  const Scenario edge = parse_scenario_yaml(
      base_yaml() + "samples_per_segment: 100000\nvia_points: 20\nverification:\n"
                    "  samples_per_segment: 1000000\n  torque_tolerance: 1\n",
      "edge.yaml");
  EXPECT_EQ(edge.samples_per_segment, limits::kMaxSamples);
  EXPECT_EQ(edge.via_points, limits::kMaxViaPoints);
  EXPECT_EQ(edge.verify_samples_per_segment, limits::kMaxVerifySamples);
}

// Error lines quote at most 80 bytes of a value, control bytes escaped;
// texts must be UTF-8 without control characters (they reach terminals,
// JSON and file names).
TEST(Scenario, ValuesQuotedSafely) {
  EXPECT_EQ(quote_value("ab"), "'ab'");
  EXPECT_EQ(quote_value("a\nb\tc\\d\x1b[2J\x7f"), "'a\\nb\\tc\\\\d\\x1b[2J\\x7f'");
  EXPECT_EQ(quote_value(std::string(100, 'x')), "'" + std::string(80, 'x') + "'... (100 bytes)");
  EXPECT_TRUE(valid_utf8("plain, \xc3\xa9t\xc3\xa9, \xe2\x82\xac, \xf0\x9f\x98\x80"));
  for (const char* bad : {"\xff", "a\xc3", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\x80"})
    EXPECT_FALSE(valid_utf8(bad)) << quote_value(bad);
  const std::string digits(100000, '9');
  try {
    parse_scenario_yaml(edit("orientation_deg: 80", "orientation_deg: " + digits), "bad.yaml");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_LT(m.size(), 250u) << m.substr(0, 300);
    const std::string quoted = quote_value(digits);  // (checked above against a hand-made value)
    EXPECT_EQ(quoted.size(), 82u + std::string("... (100000 bytes)").size());
    EXPECT_NE(m.find(quoted), std::string::npos);
  }
  expect_error(edit("name: t", "name: \"a\\e[2Jb\""), {"name", "control characters", "'a\\x1b[2Jb'"});
  expect_error(edit("name: t", "name: \"a\xff\""), {"name", "not valid UTF-8"});
  EXPECT_NO_THROW(parse_scenario_yaml(base_yaml() + "description: \"two\\nlines\"\n", "ok.yaml"));
}

// A file over 1 MiB is refused before it is parsed (a 5-million-item list
// took 27 s and 2.4 GB before its error).
TEST(Scenario, LargeFileRefusedUnread) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("armplan-large-" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream f(path);
    f << base_yaml() << "description: \"" << std::string(limits::kMaxFileBytes, 'x') << "\"\n";
  }
  try {
    load_scenario_file(path.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("larger than 1048576 bytes"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

// A scenario that skipped validate() has no start configuration; making a
// problem of it is an error, not a read past an empty vector (it was a
// SEGV). After validate() the same scenario makes its problem.
TEST(Scenario, ProblemOnlyOfAValidatedScenario) {
  Scenario s = *builtin_scenario("paper-free");
  s.validated = false;
  s.start_joints.clear();
  EXPECT_THROW(TrajectoryProblem{s}, std::invalid_argument);
  validate(s, "test");
  ASSERT_EQ(s.start_joints.size(), 3u);
  EXPECT_EQ(TrajectoryProblem(s).dimension(), 9);
  // A failed validation leaves it unvalidated.
  s.robot.gravity = -1;
  EXPECT_THROW(validate(s, "test"), InputError);
  EXPECT_THROW(TrajectoryProblem{s}, std::invalid_argument);
}

TEST(Scenario, MissingFileAndUnknownName) {
  EXPECT_THROW(load_scenario_file("/nonexistent/x.yaml"), InputError);
  try {
    resolve_scenario("nope");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'nope'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("paper-free"), std::string::npos);
  }
}
