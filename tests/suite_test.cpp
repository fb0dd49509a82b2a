// The problem suite: every instance a valid scenario of the stated family and
// dimension, reproducible and equal to the shipped suite file; obstacles
// placed as promised (checked with distances computed here); arms and
// payloads with the stated masses, limits and holdable tasks (static torques
// in closed form); the YAML route gives the same problem bit for bit.
#include <gtest/gtest.h>

#include <filesystem>

#include <cmath>
#include <map>
#include <numbers>

#include "armplan/io/scenario_yaml.hpp"
#include "armplan/model/robot.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"
#include "test_util.hpp"

using namespace armplan;

namespace {

constexpr double kPi = std::numbers::pi;

// Joint end points by summing link vectors (independent of forward_kinematics).
std::vector<std::pair<double, double>> points(const Robot& r, const std::vector<double>& q) {
  std::vector<std::pair<double, double>> p;
  double x = 0, y = 0, a = 0;
  for (int i = 0; i < r.dof(); ++i) {
    a += q[i];
    x += r.lengths[i] * std::cos(a);
    y += r.lengths[i] * std::sin(a);
    p.emplace_back(x, y);
  }
  return p;
}

double link_clearance(const Robot& r, const std::vector<double>& q, const Circle& c) {
  double best = INFINITY, ax = 0, ay = 0;
  for (const auto& [bx, by] : points(r, q)) {
    const double dx = bx - ax, dy = by - ay;
    const double u = std::clamp(((c.x - ax) * dx + (c.y - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
    best = std::min(best, std::hypot(ax + u * dx - c.x, ay + u * dy - c.y) - c.radius);
    ax = bx;
    ay = by;
  }
  return best;
}

// Static torques g sum_{k >= i} m_k (x_k - x_{i-1}) (point masses at the tips).
std::vector<double> static_torques(const Robot& r, const std::vector<double>& q) {
  const auto p = points(r, q);
  std::vector<double> tau(r.dof());
  for (int i = 0; i < r.dof(); ++i) {
    const double x0 = i == 0 ? 0.0 : p[i - 1].first;
    for (int k = i; k < r.dof(); ++k) tau[i] += r.gravity * r.masses[k] * (p[k].first - x0);
  }
  return tau;
}

}  // namespace

TEST(Suite, InstancesOfEveryFamilyWithTheirDimensions) {
  const auto entries = suite_entries("armplan-v1");
  ASSERT_EQ(entries.size(), 2u + 15 + 20 + 30 + 15);
  // Genes: n m_p angles + (n - 2) redundancy + n m_p velocities + (m_p + 1) times.
  auto genes = [](int n, int mp) { return 2 * n * mp + (n - 2) + mp + 1; };
  std::map<std::string, int> per_parameter;
  for (const SuiteEntry& e : entries) {
    const Scenario s = resolve_scenario(e.id);
    const int n = s.robot.dof(), mp = s.via_points;
    EXPECT_EQ(layout_of(s).dimension(), genes(n, mp)) << e.id;
    ++per_parameter[e.family + "/" + e.parameter];
    if (e.family == "arms") {
      EXPECT_EQ(n, e.parameter[1] - '0') << e.id;
    }
    if (e.family == "via") {
      EXPECT_EQ(mp, e.parameter[1] - '0') << e.id;
      EXPECT_EQ(s.obstacles.size(), e.parameter.find("obstacle") != std::string::npos ? 1u : 0u);
    }
    if (e.family == "obstacles") {
      EXPECT_EQ(static_cast<int>(s.obstacles.size()), e.parameter[1] - '0');
    }
  }
  for (const auto& [key, count] : per_parameter) {
    if (key.rfind("paper/", 0) != 0) {
      EXPECT_EQ(count, 5) << key;
    }
  }
  EXPECT_EQ(genes(3, 1), 9);
  EXPECT_EQ(layout_of(resolve_scenario("via/m3-free/2")).dimension(), 23);
  EXPECT_EQ(layout_of(resolve_scenario("arms/n5/1")).dimension(), 15);
}

TEST(Suite, ReproducibleAndEqualToTheShippedFile) {
  const std::string shipped =
      armplan::testing_util::slurp(std::string(ARMPLAN_SOURCE_DIR) + "/suites/armplan-v1.yaml");
  EXPECT_EQ(suite_file_yaml("armplan-v1"), shipped)
      << "a generator changed an instance of armplan-v1: results are no longer comparable; "
         "make a new suite version instead";
  EXPECT_EQ(suite_instance_yaml("obstacles/k3/4"), suite_instance_yaml("obstacles/k3/4"));
  EXPECT_NE(suite_instance_yaml("obstacles/k3/4"), suite_instance_yaml("obstacles/k3/5"));
}

TEST(Suite, ObstaclesWhereTheyArePromised) {
  for (const SuiteEntry& e : suite_entries("armplan-v1")) {
    if (e.family != "obstacles") continue;
    const Scenario s = resolve_scenario(e.id);
    const auto start = points(s.robot, s.start_joints);
    const double a0 = std::atan2(start.back().second, start.back().first);  // 90 deg
    const double a1 = std::atan2(s.goal_y, s.goal_x);                        // 180 deg
    for (const Circle& c : s.obstacles) {
      EXPECT_GE(c.radius, 0.15) << e.id;
      EXPECT_LE(c.radius, 0.4) << e.id;
      const double a = std::atan2(c.y, c.x);
      EXPECT_GE(a, std::min(a0, a1) - 1e-12) << e.id;  // in the sector the tip sweeps
      EXPECT_LE(a, std::max(a0, a1) + 1e-12) << e.id;
      EXPECT_GT(std::hypot(c.x, c.y), c.radius) << e.id;  // not on the base
      EXPECT_GT(link_clearance(s.robot, s.start_joints, c), 0.0) << e.id;
    }
    // Some goal posture (final orientation on a fine grid) clears them all.
    bool possible = false;
    for (int k = 0; k < 720 && !possible; ++k) {
      const double phi[1] = {-kPi + 2 * kPi * (k + 0.5) / 720};
      std::vector<double> q(3);
      if (std::abs(posture_from_task(s.robot, s.goal_x, s.goal_y, phi, s.goal_elbow, q.data())) > 1)
        continue;
      bool clear = true;
      for (const Circle& c : s.obstacles) clear = clear && link_clearance(s.robot, q, c) > 0;
      possible = clear;
    }
    EXPECT_TRUE(possible) << e.id;
  }
}

TEST(Suite, ArmsAndPayloadsAsStated) {
  // arms/n3: links and masses 2.5/3, limits 1.5 g m l (6, 3, 1).
  const Scenario a = resolve_scenario("arms/n3/2");
  const double ml = (2.5 / 3) * (2.5 / 3), g = 9.81;
  ASSERT_EQ(a.robot.dof(), 3);
  EXPECT_NEAR(a.robot.reach(), 2.5, 1e-12);
  EXPECT_NEAR(a.robot.torque_limits[0], 1.5 * g * ml * 6, 1e-9);  // 61.3125
  EXPECT_NEAR(a.robot.torque_limits[1], 1.5 * g * ml * 3, 1e-9);
  EXPECT_NEAR(a.robot.torque_limits[2], 1.5 * g * ml * 1, 1e-9);
  for (const SuiteEntry& e : suite_entries("armplan-v1")) {
    if (e.family != "payload" && e.family != "arms") continue;
    const Scenario s = resolve_scenario(e.id);
    if (e.family == "payload") {
      EXPECT_NEAR(s.robot.masses.back(), 0.5 * (e.parameter[1] - '0'), 1e-15) << e.id;
    }
    // The start can be held at rest.
    const auto tau = static_torques(s.robot, s.start_joints);
    for (int i = 0; i < s.robot.dof(); ++i)
      EXPECT_LE(std::abs(tau[i]), s.robot.torque_limits[i] + 1e-9) << e.id << " joint " << i + 1;
  }
}

// `suite show` YAML, read as a file, is the same problem as the id.
TEST(Suite, YamlRouteIsTheSameProblem) {
  for (const char* id : {"arms/n4/3", "via/m2-obstacle/4", "payload/x3/1"}) {
    const Scenario by_id = resolve_scenario(id);
    const Scenario by_yaml = parse_scenario_yaml(suite_instance_yaml(id), "show");
    const Scenario generated = suite_instance(id);
    const TrajectoryProblem p1(by_id), p2(by_yaml), p3(generated);
    std::vector<double> x(p1.dimension());
    for (int i = 0; i < p1.dimension(); ++i)
      x[i] = p1.lower()[i] + (p1.upper()[i] - p1.lower()[i]) * (0.3 + 0.4 * ((i * 7) % 5) / 4.0);
    const double f1 = p1.criteria(x.data()).f_f, f2 = p2.criteria(x.data()).f_f;
    EXPECT_EQ(f1, f2) << id;
    EXPECT_NEAR(p3.criteria(x.data()).f_f, f1, 1e-12 * std::abs(f1)) << id;
  }
}

// What armplan writes it reads back: every instance of the suite and every
// shipped scenario file, written as YAML and read again, is the same
// scenario (its YAML a fixed point) and the same problem to the last bit.
TEST(Suite, EveryInstanceAndFileRoundTrips) {
  std::vector<std::string> names;
  for (const SuiteEntry& e : suite_entries("armplan-v1")) names.push_back(e.id);
  for (const auto& f : std::filesystem::directory_iterator(std::string(ARMPLAN_SOURCE_DIR) + "/scenarios"))
    names.push_back(f.path().string());
  ASSERT_EQ(names.size(), 85u);
  for (const std::string& name : names) {
    const Scenario s = resolve_scenario(name);
    const std::string yaml = scenario_to_yaml(s);
    const Scenario back = parse_scenario_yaml(yaml, name + " (written back)");
    EXPECT_EQ(scenario_to_yaml(back), yaml) << name;
    const TrajectoryProblem p1(s), p2(back);
    ASSERT_EQ(p1.dimension(), p2.dimension()) << name;
    std::vector<double> x(p1.dimension());
    for (int i = 0; i < p1.dimension(); ++i) x[i] = 0.5 * (p1.lower()[i] + p1.upper()[i]);
    EXPECT_EQ(p1.criteria(x.data()).f_f, p2.criteria(x.data()).f_f) << name;
  }
}

TEST(Suite, UnknownNamesAreErrors) {
  EXPECT_THROW(suite_entries("armplan-v0"), InputError);
  EXPECT_THROW(suite_instance("obstacles/k4/1"), InputError);
  EXPECT_THROW(suite_instance("obstacles/k1/6"), InputError);
  EXPECT_THROW(suite_instance("obstacles/k1/01"), InputError);
  EXPECT_FALSE(is_suite_instance("scenarios/paper-free.yaml"));
  EXPECT_TRUE(is_suite_instance("via/m3-obstacle/5"));
}
