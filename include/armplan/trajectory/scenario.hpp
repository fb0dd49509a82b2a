// A scenario: the robot, the task, the obstacles and every setting of the
// criteria, the smooth form and the verification. Defaults are those of
// formulation.md; the paper's two case studies are built in.
#pragma once

#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "armplan/core/input_error.hpp"
#include "armplan/model/robot.hpp"

namespace armplan {

struct Circle {
  double x = 0, y = 0, radius = 0;
};

struct Interval {
  double lower = 0, upper = 0;
};

// A configuration given as a task-space pose (solved by IK) or as joint angles.
struct PoseSpec {
  std::vector<double> joints;  // if non-empty: relative joint angles [rad]
  double x = 0, y = 0;         // end-effector position [m]
  double orientation = 0;      // phi_n [rad] (n >= 3)
  Elbow elbow = Elbow::positive;
};

// The relative slack of a deadline (Scenario::max_time) in the dense check:
// Ipopt meets its constraints to ~1e-8, not exactly.
inline constexpr double kDeadlineTolerance = 1e-6;
// Verification in continuous time: the true minimum clearance between the
// dense samples (refined to ~1e-11 s) may be this far below
// clearance_tolerance [m]: the round-off of a solution that touches an
// obstacle (a constrained solver meets its rows to ~1e-10 m at the instants
// it constrains, and the minimum moves between them).
inline constexpr double kContinuousClearanceSlack = 1e-9;
// The clearance margin [m] a view of the exchange method adds to every
// clearance row (smooth.clearance_margin m becomes m + 1e-6): a solution that
// touches the obstacle at its constrained instants keeps 1 um there, so that
// the dips between them (a link sliding along an obstacle) end within
// kContinuousClearanceSlack of the tolerance in a round or two.
inline constexpr double kExchangeClearanceMargin = 1e-6;
// The exchange method's torque threshold: it adds a point where |tau| /
// tau_max exceeds 1 by more than this (or than verification.torque_tolerance
// if that is smaller), so that its answer's peak ratio is <= 1 to the
// precision of a constrained solver, not only within the dense check's
// tolerance (TrajectoryProblem::exchange_points).
inline constexpr double kExchangeTorqueSlack = 1e-5;
// The relative margin of TrajectoryProblem::tightened(): three times the
// exchange method's slack, so that its rounds add a row wherever |tau| /
// tau_max exceeds (1 - 3e-5)(1 + 1e-5), about 1 - 2e-5: twice the slack
// under the limit itself.
inline constexpr double kTightenedTorqueMargin = 3 * kExchangeTorqueSlack;

struct Scenario {
  std::string name;
  std::string description;
  Robot robot;
  PoseSpec start;
  double goal_x = 0, goal_y = 0;
  Elbow goal_elbow = Elbow::positive;
  int via_points = 1;
  std::vector<Circle> obstacles;
  double weights[4] = {1, 2, 2, 1};  // beta_1..beta_4 (eq. 26)

  // Gene bounds (eqs. 34-37).
  Interval via_angle;           // each via joint angle
  Interval via_velocity;        // each via joint velocity
  Interval segment_time;        // each segment duration
  Interval redundancy;          // final orientation q_g (and free proximal joints)

  int samples_per_segment = 50;    // b = samples * (m_p + 1) - m_p
  int verify_samples_per_segment = 2000;
  // A deadline: feasible only if t_T <= max_time (1 + kDeadlineTolerance);
  // the smooth form gets the row t_T / max_time - 1. +inf (the default): none.
  // The epsilon-constraint sweep of `armplan pareto` sets it.
  double max_time = std::numeric_limits<double>::infinity();
  double torque_tolerance = 1e-3;  // feasible: peak |tau|/tau_max <= 1 + this
  double clearance_tolerance = 0;  // feasible: min clearance >= this [m]

  // Smooth constrained form (for gradient solvers).
  double clearance_margin = 0.0;   // clearance >= radius + margin [m] (the exchange method
                                   // makes the dense check hold without one)
  double torque_margin = 0.0;      // |tau| <= (1 - margin) tau_max
  double smoothing = 1e-4;         // |d| ~ sqrt(d^2 + s^2) - s
  // The exchange method (TrajectoryProblem::exchange): after a local
  // solver's polish fails the dense check, up to this many rounds of adding
  // the dense grid's worst points as constraints and polishing again (0: off).
  int exchange_rounds = 10;

  // Derived by validate(): the start configuration in joint space, and
  // whether validate() passed (a TrajectoryProblem is made only of a
  // validated scenario; change a field after it, validate again).
  std::vector<double> start_joints;
  bool validated = false;
};

// What a scenario may ask for: every number is finite and within these, so
// that any run is bounded in time and memory (docs/formulation.md, "Limits").
namespace limits {
inline constexpr int kMaxLinks = 20;
inline constexpr int kMaxViaPoints = 20;
inline constexpr int kMaxObstacles = 1000;
inline constexpr int kMaxSamples = 100'000;         // samples_per_segment
inline constexpr int kMaxVerifySamples = 1'000'000;  // verification.samples_per_segment
inline constexpr int kMaxExchangeRounds = 100;       // smooth.exchange_rounds
inline constexpr double kMaxTime = 1e6;              // s, max_time when finite
inline constexpr double kMaxLength = 1000;           // m, each link
inline constexpr double kMaxMass = 1e6;              // kg, each link
inline constexpr double kMaxTorque = 1e9;            // N m, each torque limit
inline constexpr double kMaxGravity = 1000;          // m/s^2 (about 100 g)
inline constexpr double kMaxCoordinate = 1e4;        // m, positions and obstacle centres
inline constexpr double kMaxAngle = 100;             // rad, angle bounds (about 16 turns)
inline constexpr double kMaxVelocity = 1000;         // rad/s, via-velocity bounds
inline constexpr double kMaxSegmentTime = 1e4;       // s, segment-time bounds
inline constexpr double kMaxWeight = 1e6;            // each criterion weight
inline constexpr size_t kMaxFileBytes = 1 << 20;     // a scenario file: 1 MiB
}  // namespace limits

// Checks every field against its meaning and the limits above and resolves
// the start configuration; throws InputError naming `where` (a file name or
// "built-in"), the field and the value.
void validate(Scenario& s, const std::string& where);

// Layout of the decision vector (paper eq. 25, generalised): via angles
// (n m_p, via point major), redundancy (n - 2), via velocities (n m_p),
// segment times (m_p + 1). For the case study:
// [q1, q2, q3, qg, q1', q2', q3', t1, t2].
struct Layout {
  int joints = 0, via_points = 0;
  int angles() const { return 0; }
  int redundancy() const { return joints * via_points; }
  int velocities() const { return redundancy() + redundancy_count(joints); }
  int times() const { return velocities() + joints * via_points; }
  int dimension() const { return times() + via_points + 1; }
};
Layout layout_of(const Scenario& s);
std::vector<double> lower_bounds(const Scenario& s);
std::vector<double> upper_bounds(const Scenario& s);
std::vector<std::string> gene_names(const Scenario& s);

// The built-in scenarios: "paper-free" and "paper-obstacle" (section 6).
std::vector<std::string> builtin_scenarios();
std::optional<Scenario> builtin_scenario(const std::string& name);

// The paper's Table 1 for a built-in scenario (its one GA run): the fitness
// implied by its criteria (weights 1, 2, 2, 1 and f_ot = 0), t_T [s], f_q
// [rad], f_c [m]. None for any other scenario. The one copy of these numbers.
struct PaperResult {
  double fitness = 0, t_T = 0, f_q = 0, f_c = 0;
};
std::optional<PaperResult> paper_table1(const std::string& scenario);

}  // namespace armplan
