// The criteria and the verification against hand-computed values: a 2R arm
// whose first joint alone turns 90 degrees along one quintic, so that every
// criterion has a closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "armplan/trajectory/trajectory_problem.hpp"

using namespace armplan;
constexpr double kPi = std::numbers::pi;

namespace {

// Start (0, 90) deg, goal = FK(90, 90) deg = (-1, 1); elbow positive keeps
// joint 2 at 90 deg, so joint 1 follows theta(t) = pi/2 s(t/T), s the
// minimum-jerk quintic 10 u^3 - 15 u^4 + 6 u^5.
Scenario quarter_turn(std::vector<Circle> obstacles = {}, std::vector<double> limits = {1000, 1000}) {
  Scenario s = *builtin_scenario("paper-free");
  s.name = "quarter-turn";
  s.robot.lengths = {1, 1};
  s.robot.masses = {1, 1};
  s.robot.torque_limits = limits;
  s.start = PoseSpec{};
  s.start.joints = {0.0, kPi / 2};
  s.goal_x = -1;
  s.goal_y = 1;
  s.goal_elbow = Elbow::positive;
  s.via_points = 0;
  s.obstacles = std::move(obstacles);
  validate(s, "test");
  return s;
}

double s_of(double u) { return u * u * u * (10 - 15 * u + 6 * u * u); }
double sd_of(double u) { return 30 * u * u * (1 - u) * (1 - u); }
double sdd_of(double u) { return 60 * u * (1 - u) * (1 - 2 * u); }

}  // namespace

TEST(Criteria, QuarterTurnClosedForm) {
  const TrajectoryProblem p(quarter_turn());
  ASSERT_EQ(p.dimension(), 1);
  const double T = 2.0;
  const Criteria c = p.criteria(&T);
  const int b = 50;
  ASSERT_EQ(p.criteria_samples(), b);
  double chords = 0;
  for (int j = 1; j < b; ++j) {
    const double d = kPi / 2 * (s_of(double(j) / (b - 1)) - s_of(double(j - 1) / (b - 1)));
    chords += 2 * std::sqrt(2.0) * std::sin(std::abs(d) / 2);  // tip radius sqrt(2)
  }
  EXPECT_NEAR(c.f_q, kPi / 2, 1e-12);  // monotone: travel = |pi/2|
  EXPECT_NEAR(c.f_c, chords, 1e-12);
  EXPECT_NEAR(c.t_T, T, 0);
  EXPECT_EQ(c.f_ot, 0.0);
  EXPECT_FALSE(c.collision);
  EXPECT_NEAR(c.f_f, 2 * kPi / 2 + 2 * chords + T, 1e-12);  // weights [1, 2, 2, 1]
  EXPECT_EQ(c.fitness, c.f_f);
}

// f_ot against the closed-form 2R dynamics along the same closed-form motion.
TEST(Criteria, ExcessTorqueClosedForm) {
  const double lim1 = 5, lim2 = 3;
  const TrajectoryProblem p(quarter_turn({}, {lim1, lim2}));
  const double T = 1.5, g = 9.81;
  const int b = 50;
  double expected = 0, peak = 0;
  auto torques = [&](double u, double* t1, double* t2) {
    const double q1 = kPi / 2 * s_of(u), qd1 = kPi / 2 * sd_of(u) / T,
                 qdd1 = kPi / 2 * sdd_of(u) / (T * T);
    const double q2 = kPi / 2;  // constant, qd2 = qdd2 = 0
    const double c2 = std::cos(q2), s2 = std::sin(q2);
    const double M11 = 2 + 1 + 2 * c2, M12 = 1 + c2;
    *t1 = M11 * qdd1 + g * (2 * std::cos(q1) + std::cos(q1 + q2));
    *t2 = M12 * qdd1 + s2 * qd1 * qd1 + g * std::cos(q1 + q2);
  };
  for (int j = 0; j < b; ++j) {
    double t1, t2;
    torques(double(j) / (b - 1), &t1, &t2);
    expected += std::max(0.0, std::abs(t1) - lim1) + std::max(0.0, std::abs(t2) - lim2);
  }
  for (int j = 0; j <= 20000; ++j) {
    double t1, t2;
    torques(double(j) / 20000, &t1, &t2);
    peak = std::max({peak, std::abs(t1) / lim1, std::abs(t2) / lim2});
  }
  const Criteria c = p.criteria(&T);
  EXPECT_GT(expected, 1.0);
  EXPECT_NEAR(c.f_ot, expected, 1e-9 * expected);
  const Verification v = p.verify(&T);
  EXPECT_EQ(v.samples, 2000);
  EXPECT_NEAR(v.peak_torque_ratio, peak, 1e-4 * peak);  // grid 2000 vs 20001
  EXPECT_FALSE(v.feasible);
}

TEST(Criteria, ClearanceAndCollision) {
  const double T = 2.0;
  {
    // Far obstacle: the closest approach is link 1 at t = 0 ((0,0)-(1,0)), or
    // link 2 ((1,0)-(1,1)), both 4 m from (5, 0): clearance 4 - 1 = 3.
    const TrajectoryProblem p(quarter_turn({{5.0, 0.0, 1.0}}));
    const Verification v = p.verify(&T);
    EXPECT_NEAR(v.min_clearance, 3.0, 1e-12);
    EXPECT_TRUE(v.feasible);
    EXPECT_FALSE(p.criteria(&T).collision);
  }
  {
    // An obstacle of radius 0.1 on the 45-degree line, 0.42 sqrt(2) m out:
    // clear of the arm at the start (link 1 along x) and at the goal (link 1
    // along y), crossed by link 1 halfway: collision, f = +inf. Link 1 at
    // angle theta passes the centre at r_c |sin(theta - pi/4)|; on the
    // verification grid (u = j / 1999, theta = pi/2 s(u)) the least of these
    // is above 0, and in continuous time it is 0 (theta = pi/4): the
    // clearance is -0.1 exactly (link 2 stays farther). (Brent's method
    // meets the kink of |sin| to ~1e-10 m.)
    const double rc = 0.42 * std::sqrt(2.0);
    const TrajectoryProblem p(quarter_turn({{0.42, 0.42, 0.1}}));
    const Criteria c = p.criteria(&T);
    EXPECT_TRUE(c.collision);
    EXPECT_TRUE(std::isinf(c.fitness));
    EXPECT_TRUE(std::isfinite(c.f_f));
    double closest = INFINITY;
    for (int j = 0; j < 2000; ++j)
      closest = std::min(closest, rc * std::abs(std::sin(kPi / 2 * s_of(j / 1999.0) - kPi / 4)));
    EXPECT_GT(closest, 1e-4);  // the grid misses the crossing
    const Verification v = p.verify(&T);
    EXPECT_NEAR(v.min_clearance, -0.1, 1e-9);
    EXPECT_LT(v.min_clearance, -0.09);
    EXPECT_FALSE(v.feasible);
  }
  // The same obstacle where the arm is at rest is an error at load: over the
  // start posture (0.1 m below link 1), over the base, over the goal posture.
  for (const Circle& o : {Circle{0.5, -0.1, 0.2}, Circle{0.1, 0.0, 0.3}, Circle{-0.5, 1.0, 0.1}}) {
    try {
      quarter_turn({o});
      ADD_FAILURE() << "no error for the obstacle at (" << o.x << ", " << o.y << ")";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("obstacles"), std::string::npos) << e.what();
    }
  }
}

TEST(Criteria, UnreachableFinalPostureIsInfinite) {
  const TrajectoryProblem p(*builtin_scenario("paper-free"));
  // qg = 0 puts the wrist at (-2.5, 0), beyond l1 + l2 = 2.
  const double x[9] = {1, 0.5, -0.5, 0.0, 0, 0, 0, 2, 2};
  const Criteria c = p.criteria(x);
  EXPECT_FALSE(c.reachable);
  EXPECT_TRUE(std::isinf(c.fitness));
  EXPECT_EQ(p.fitness(x), c.fitness);
  EXPECT_FALSE(p.verify(x).feasible);
  EXPECT_EQ(p.counts().fitness, 1);
}

// The sampling count b of formulation.md and the constraint count.
TEST(Criteria, SampleAndConstraintCounts) {
  const TrajectoryProblem free(*builtin_scenario("paper-free"));
  const TrajectoryProblem obst(*builtin_scenario("paper-obstacle"));
  EXPECT_EQ(free.criteria_samples(), 99);  // 50 (m_p + 1) - m_p
  EXPECT_EQ(free.num_constraints(), 99 * 3 + 1);
  EXPECT_EQ(obst.num_constraints(), 99 * (3 + 3) + 1);
  EXPECT_EQ(free.dimension(), 9);
}
