// FK/IK round trips on random poses, both branches; unreachable poses; the
// case study's start configuration from formulation.md.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "armplan/model/robot.hpp"
#include "armplan/trajectory/scenario.hpp"

using namespace armplan;
constexpr double kPi = std::numbers::pi;

namespace {
Robot case_study() {
  Robot r;
  r.lengths = {1, 1, 0.5};
  r.masses = {1, 1, 0.5};
  r.torque_limits = {45, 20, 5};
  return r;
}
}  // namespace

TEST(Kinematics, ForwardKinematicsHandComputed) {
  const Robot r = case_study();
  const double q[3] = {kPi / 2, -kPi / 2, kPi / 2};
  Vec2<double> p[3];
  forward_kinematics(r, q, p);
  EXPECT_NEAR(p[0].x, 0, 1e-15);
  EXPECT_NEAR(p[0].y, 1, 1e-15);
  EXPECT_NEAR(p[1].x, 1, 1e-15);
  EXPECT_NEAR(p[1].y, 1, 1e-15);
  EXPECT_NEAR(p[2].x, 1, 1e-15);
  EXPECT_NEAR(p[2].y, 1.5, 1e-15);
}

TEST(Kinematics, RoundTrip3RBothBranches) {
  const Robot r = case_study();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  int tested = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    double q[3] = {u(rng), u(rng), u(rng)};
    if (std::abs(std::sin(q[1])) < 1e-3) continue;  // elbow sign undefined
    Vec2<double> p[3];
    forward_kinematics(r, q, p);
    const double phi = q[0] + q[1] + q[2];
    const Elbow branch = q[1] > 0 ? Elbow::positive : Elbow::negative;
    double sol[3];
    const double red[1] = {phi};
    const double c = posture_from_task(r, p[2].x, p[2].y, red, branch, sol);
    ASSERT_LE(std::abs(c), 1.0);
    for (int j = 0; j < 3; ++j) {
      const double d = std::remainder(sol[j] - q[j], 2 * kPi);
      EXPECT_NEAR(d, 0, 1e-9) << "joint " << j << " trial " << trial;
      EXPECT_GT(sol[j], -kPi);
      EXPECT_LE(sol[j], kPi);
    }
    // The other branch reaches the same pose with the elbow mirrored.
    double other[3];
    posture_from_task(r, p[2].x, p[2].y, red, branch == Elbow::positive ? Elbow::negative : Elbow::positive, other);
    Vec2<double> po[3];
    forward_kinematics(r, other, po);
    EXPECT_NEAR(po[2].x, p[2].x, 1e-9);
    EXPECT_NEAR(po[2].y, p[2].y, 1e-9);
    EXPECT_NEAR(std::remainder(other[0] + other[1] + other[2] - phi, 2 * kPi), 0, 1e-9);
    EXPECT_NEAR(other[1], -sol[1], 1e-9);
    ++tested;
  }
  EXPECT_GT(tested, 4900);
}

TEST(Kinematics, RoundTrip2R) {
  Robot r;
  r.lengths = {1.2, 0.7};
  r.masses = {1, 1};
  r.torque_limits = {10, 10};
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int trial = 0; trial < 2000; ++trial) {
    double q[2] = {u(rng), u(rng)};
    if (std::abs(std::sin(q[1])) < 1e-3) continue;
    Vec2<double> p[2];
    forward_kinematics(r, q, p);
    double sol[2];
    const double c = posture_from_task<double>(r, p[1].x, p[1].y, nullptr,
                                               q[1] > 0 ? Elbow::positive : Elbow::negative, sol);
    ASSERT_LE(std::abs(c), 1.0);
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(std::remainder(sol[j] - q[j], 2 * kPi), 0, 1e-9);
  }
}

TEST(Kinematics, UnreachableReported) {
  const Robot r = case_study();
  double q[3];
  // Wrist beyond l1 + l2 = 2.
  const double red1[1] = {0.0};
  EXPECT_GT(std::abs(posture_from_task(r, 2.6, 0.0, red1, Elbow::positive, q)), 1.0);
  // Goal (-2, 0) with the hand pointing away (qg = 0): wrist at (-2.5, 0).
  EXPECT_GT(std::abs(posture_from_task(r, -2.0, 0.0, red1, Elbow::positive, q)), 1.0);
  // qg = pi: wrist at (-1.5, 0), reachable.
  const double red2[1] = {kPi};
  EXPECT_LE(std::abs(posture_from_task(r, -2.0, 0.0, red2, Elbow::positive, q)), 1.0);
}

// formulation.md: start (0, 2.3, 80 deg), q2 > 0 -> (67.55, 50.40, -37.95) deg.
TEST(Kinematics, PaperStartConfiguration) {
  const Scenario s = *builtin_scenario("paper-free");
  ASSERT_EQ(s.start_joints.size(), 3u);
  EXPECT_NEAR(s.start_joints[0] * 180 / kPi, 67.55, 0.005);
  EXPECT_NEAR(s.start_joints[1] * 180 / kPi, 50.40, 0.005);
  EXPECT_NEAR(s.start_joints[2] * 180 / kPi, -37.95, 0.005);
}

TEST(Kinematics, WrapAngle) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2 * kPi, 1e-15);
  EXPECT_DOUBLE_EQ(wrap_angle(0.3), 0.3);
}
