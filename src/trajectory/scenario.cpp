#include "armplan/trajectory/scenario.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace armplan {
namespace {

constexpr double kPi = std::numbers::pi;

[[noreturn]] void fail(const std::string& where, const std::string& field,
                       const std::string& what) {
  throw InputError(where + ": field '" + field + "': " + what);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

void check_positive(const std::string& where, const std::string& field,
                    const std::vector<double>& v, size_t n, double max, const char* unit) {
  if (v.size() != n)
    fail(where, field, "expected " + std::to_string(n) + " values (one per joint), got " +
                           std::to_string(v.size()));
  for (size_t i = 0; i < v.size(); ++i)
    if (!(v[i] > 0 && v[i] <= max))
      fail(where, field + "[" + std::to_string(i) + "]",
           "must be in (0, " + num(max) + "] " + unit + ", got " + num(v[i]));
}

// |bound| <= max, lower <= upper.
void check_interval(const std::string& where, const std::string& field, Interval iv, double max,
                    const char* unit) {
  if (!(std::abs(iv.lower) <= max) || !(std::abs(iv.upper) <= max))
    fail(where, field, "bounds must be finite and within +-" + num(max) + " " + unit + ", got [" +
                           num(iv.lower) + ", " + num(iv.upper) + "]");
  if (iv.lower > iv.upper)
    fail(where, field, "lower bound " + num(iv.lower) + " is greater than upper bound " +
                           num(iv.upper));
}

void check_range(const std::string& where, const std::string& field, double v, double lo,
                 double hi, const char* unit) {
  if (!(v >= lo && v <= hi))
    fail(where, field, "must be in [" + num(lo) + ", " + num(hi) + "]" + unit + ", got " + num(v));
}

// Is the goal position reachable for some orientation in the redundancy bounds?
bool goal_reachable(const Scenario& s) {
  const Robot& r = s.robot;
  const int n = r.dof();
  const double g = std::hypot(s.goal_x, s.goal_y);
  if (n == 2)
    return g <= r.lengths[0] + r.lengths[1] + 1e-12 &&
           g >= std::abs(r.lengths[0] - r.lengths[1]) - 1e-12;
  if (n > 3) return g <= r.reach() + 1e-12;
  const double inner = std::abs(r.lengths[0] - r.lengths[1]);
  const double outer = r.lengths[0] + r.lengths[1];
  // Scan the orientation interval finely; the reachable set of orientations is
  // an arc, so a fine scan finds it unless it is a sliver under 1e-4 rad.
  const int steps = 62832;
  for (int k = 0; k <= steps; ++k) {
    const double phi = s.redundancy.lower +
                       (s.redundancy.upper - s.redundancy.lower) * k / steps;
    const double w = std::hypot(s.goal_x - r.lengths[2] * std::cos(phi),
                                s.goal_y - r.lengths[2] * std::sin(phi));
    if (w <= outer + 1e-12 && w >= inner - 1e-12) return true;
  }
  return false;
}

// The first obstacle the arm at posture q passes through (distance from its
// centre to a link below its radius), or -1.
int obstacle_hit(const Scenario& s, const std::vector<double>& q) {
  const int n = s.robot.dof();
  std::vector<Vec2<double>> p(static_cast<size_t>(n));
  forward_kinematics(s.robot, q.data(), p.data());
  for (size_t o = 0; o < s.obstacles.size(); ++o) {
    const Circle& c = s.obstacles[o];
    Vec2<double> a{0.0, 0.0};
    for (int k = 0; k < n; ++k) {
      if (segment_distance2(a, p[k], c.x, c.y) < c.radius * c.radius) return static_cast<int>(o);
      a = p[k];
    }
  }
  return -1;
}

// A task no trajectory can do, found at load rather than after a whole run
// to "fitness inf": an obstacle over the base, over the arm at its start
// posture, or over every goal posture (2 and 3 links: the goal postures of
// the orientations in bounds, scanned in 0.01 rad steps; for more links the
// goal postures are a surface, not checked here).
void check_possible_at_rest(const Scenario& s, const std::string& where) {
  const Robot& r = s.robot;
  const int n = r.dof();
  for (size_t o = 0; o < s.obstacles.size(); ++o)
    if (std::hypot(s.obstacles[o].x, s.obstacles[o].y) < s.obstacles[o].radius)
      fail(where, "obstacles[" + std::to_string(o) + "]", "covers the arm's base (0, 0)");
  if (const int o = obstacle_hit(s, s.start_joints); o >= 0)
    fail(where, "obstacles[" + std::to_string(o) + "]",
         "the arm at its start posture passes through it");
  if (s.obstacles.empty() || n > 3) return;
  const int steps = n == 2 ? 0 : std::max(1, static_cast<int>((s.redundancy.upper - s.redundancy.lower) / 0.01));
  int reachable = 0, last = -1;
  for (int k = 0; k <= steps; ++k) {
    const double phi = s.redundancy.lower + (s.redundancy.upper - s.redundancy.lower) * k / std::max(1, steps);
    std::vector<double> q(static_cast<size_t>(n));
    const double red[1] = {phi};
    if (std::abs(posture_from_task(r, s.goal_x, s.goal_y, red, s.goal_elbow, q.data())) > 1.0 + 1e-12)
      continue;
    ++reachable;
    last = obstacle_hit(s, q);
    if (last < 0) return;  // a goal posture clear of every obstacle
  }
  if (reachable > 0)
    fail(where, "obstacles",
         n == 2 ? "the arm at its goal posture passes through obstacles[" + std::to_string(last) + "]"
                : "every goal posture (final orientation in bounds) passes through an obstacle");
}

}  // namespace

void validate(Scenario& s, const std::string& where) {
  s.validated = false;
  const Robot& r = s.robot;
  const int n = r.dof();
  using namespace limits;
  if (n < 2 || n > kMaxLinks)
    fail(where, "robot.lengths",
         "need 2 to " + std::to_string(kMaxLinks) + " links, got " + std::to_string(n));
  check_positive(where, "robot.lengths", r.lengths, n, kMaxLength, "m");
  check_positive(where, "robot.masses", r.masses, n, kMaxMass, "kg");
  check_positive(where, "robot.torque_limits", r.torque_limits, n, kMaxTorque, "N m");
  check_range(where, "robot.gravity", r.gravity, 0, kMaxGravity, " m/s^2");
  if (s.via_points < 0 || s.via_points > kMaxViaPoints)
    fail(where, "via_points",
         "must be in 0.." + std::to_string(kMaxViaPoints) + ", got " + std::to_string(s.via_points));
  for (int i = 0; i < 4; ++i)
    check_range(where, "weights[" + std::to_string(i) + "]", s.weights[i], 0, kMaxWeight, "");
  check_interval(where, "bounds.via_angle", s.via_angle, kMaxAngle, "rad");
  check_interval(where, "bounds.via_velocity", s.via_velocity, kMaxVelocity, "rad/s");
  check_interval(where, "bounds.segment_time", s.segment_time, kMaxSegmentTime, "s");
  check_interval(where, "bounds.final_orientation", s.redundancy, kMaxAngle, "rad");
  if (!(s.segment_time.lower > 0))
    fail(where, "bounds.segment_time",
         "lower bound must be positive, got " + num(s.segment_time.lower));
  if (s.samples_per_segment < 2 || s.samples_per_segment > kMaxSamples)
    fail(where, "samples_per_segment",
         "must be in 2.." + std::to_string(kMaxSamples) + ", got " + std::to_string(s.samples_per_segment));
  if (s.verify_samples_per_segment < 2 || s.verify_samples_per_segment > kMaxVerifySamples)
    fail(where, "verification.samples_per_segment",
         "must be in 2.." + std::to_string(kMaxVerifySamples) + ", got " +
             std::to_string(s.verify_samples_per_segment));
  // A torque tolerance of 1 would pass twice the limit; a clearance tolerance
  // lets a path into an obstacle by that much.
  check_range(where, "verification.torque_tolerance", s.torque_tolerance, 0, 1,
              " (a fraction of the limit)");
  check_range(where, "verification.clearance_tolerance", s.clearance_tolerance, 0, 1, " m");
  check_range(where, "smooth.clearance_margin", s.clearance_margin, 0, 1, " m");
  if (!(s.torque_margin >= 0 && s.torque_margin < 1))
    fail(where, "smooth.torque_margin", "must be in [0, 1), got " + num(s.torque_margin));
  if (!(s.smoothing > 0 && s.smoothing <= 1))
    fail(where, "smooth.smoothing", "must be in (0, 1], got " + num(s.smoothing));
  if (!(std::isinf(s.max_time) && s.max_time > 0) && !(s.max_time > 0 && s.max_time <= kMaxTime))
    fail(where, "max_time", "must be in (0, " + num(kMaxTime) + "] s or absent, got " + num(s.max_time));
  if (s.exchange_rounds < 0 || s.exchange_rounds > kMaxExchangeRounds)
    fail(where, "smooth.exchange_rounds",
         "must be in 0.." + std::to_string(kMaxExchangeRounds) + ", got " +
             std::to_string(s.exchange_rounds));
  if (s.obstacles.size() > static_cast<size_t>(kMaxObstacles))
    fail(where, "obstacles",
         "at most " + std::to_string(kMaxObstacles) + ", got " + std::to_string(s.obstacles.size()));
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const Circle& c = s.obstacles[i];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    if (!(std::abs(c.x) <= kMaxCoordinate) || !(std::abs(c.y) <= kMaxCoordinate))
      fail(where, f + ".center",
           "must be within +-" + num(kMaxCoordinate) + " m, got [" + num(c.x) + ", " + num(c.y) + "]");
    if (!(c.radius > 0 && c.radius <= kMaxCoordinate))
      fail(where, f + ".radius", "must be in (0, " + num(kMaxCoordinate) + "] m, got " + num(c.radius));
  }
  if (!(std::abs(s.goal_x) <= kMaxCoordinate) || !(std::abs(s.goal_y) <= kMaxCoordinate))
    fail(where, "goal.position", "must be within +-" + num(kMaxCoordinate) + " m, got [" +
                                     num(s.goal_x) + ", " + num(s.goal_y) + "]");
  for (size_t i = 0; i < s.start.joints.size(); ++i)
    if (!(std::abs(s.start.joints[i]) <= kMaxAngle))
      fail(where, "start.joints_deg[" + std::to_string(i) + "]",
           "must be within +-" + num(kMaxAngle * 180 / kPi) + " deg, got " +
               num(s.start.joints[i] * 180 / kPi));
  if (s.start.joints.empty()) {
    if (!(std::abs(s.start.x) <= kMaxCoordinate) || !(std::abs(s.start.y) <= kMaxCoordinate))
      fail(where, "start.position", "must be within +-" + num(kMaxCoordinate) + " m, got [" +
                                        num(s.start.x) + ", " + num(s.start.y) + "]");
    if (!(std::abs(s.start.orientation) <= kMaxAngle))
      fail(where, "start.orientation_deg",
           "must be within +-" + num(kMaxAngle * 180 / kPi) + " deg, got " +
               num(s.start.orientation * 180 / kPi));
  }

  // Start configuration.
  if (!s.start.joints.empty()) {
    if (static_cast<int>(s.start.joints.size()) != n)
      fail(where, "start.joints_deg",
           "expected " + std::to_string(n) + " values, got " +
               std::to_string(s.start.joints.size()));
    s.start_joints = s.start.joints;
  } else {
    if (n > 3)
      fail(where, "start",
           "a pose start needs a 2- or 3-link arm; give start.joints_deg for " +
               std::to_string(n) + " links");
    std::vector<double> q(n);
    const double red[1] = {s.start.orientation};
    const double c = posture_from_task(r, s.start.x, s.start.y, red, s.start.elbow, q.data());
    if (std::abs(c) > 1.0 + 1e-12) {
      std::ostringstream os;
      os << "start pose (" << s.start.x << ", " << s.start.y;
      if (n == 3) os << ", " << s.start.orientation * 180 / kPi << " deg";
      os << ") is out of reach";
      fail(where, "start", os.str());
    }
    s.start_joints = q;
  }
  if (!goal_reachable(s)) {
    std::ostringstream os;
    os << "goal position (" << s.goal_x << ", " << s.goal_y
       << ") is out of reach for every orientation in bounds";
    fail(where, "goal.position", os.str());
  }
  check_possible_at_rest(s, where);
  s.validated = true;
}

Layout layout_of(const Scenario& s) { return Layout{s.robot.dof(), s.via_points}; }

namespace {
// One end of every gene's interval, in the layout's order.
std::vector<double> bounds(const Scenario& s, double Interval::*end) {
  const Layout L = layout_of(s);
  std::vector<double> b(L.dimension());
  for (int i = 0; i < L.redundancy(); ++i) b[i] = s.via_angle.*end;
  for (int i = L.redundancy(); i < L.velocities(); ++i) b[i] = s.redundancy.*end;
  for (int i = L.velocities(); i < L.times(); ++i) b[i] = s.via_velocity.*end;
  for (int i = L.times(); i < L.dimension(); ++i) b[i] = s.segment_time.*end;
  return b;
}
}  // namespace

std::vector<double> lower_bounds(const Scenario& s) { return bounds(s, &Interval::lower); }
std::vector<double> upper_bounds(const Scenario& s) { return bounds(s, &Interval::upper); }

std::vector<std::string> gene_names(const Scenario& s) {
  const Layout L = layout_of(s);
  std::vector<std::string> names;
  const bool one = s.via_points == 1;
  // Built with append: GCC 12 warns falsely (-Wrestrict, PR 105329) on
  // "literal" + std::string here.
  auto name = [](const char* stem, int a, int b) {
    std::string n(stem);
    n.append(std::to_string(a));
    if (b > 0) n.append("_").append(std::to_string(b));
    return n;
  };
  for (int v = 0; v < s.via_points; ++v)
    for (int j = 0; j < L.joints; ++j) names.push_back(name("q", j + 1, one ? 0 : v + 1));
  for (int k = 0; k < redundancy_count(L.joints); ++k)
    names.push_back(k + 1 == redundancy_count(L.joints) ? std::string("qg") : name("qf", k + 1, 0));
  for (int v = 0; v < s.via_points; ++v)
    for (int j = 0; j < L.joints; ++j) names.push_back(name("qd", j + 1, one ? 0 : v + 1));
  for (int k = 0; k <= s.via_points; ++k) names.push_back(name("t", k + 1, 0));
  return names;
}

std::vector<std::string> builtin_scenarios() { return {"paper-free", "paper-obstacle"}; }

std::optional<PaperResult> paper_table1(const std::string& scenario) {
  if (scenario == "paper-free") return PaperResult{13.14, 2.76, 1.91, 3.28};
  if (scenario == "paper-obstacle") return PaperResult{25.63, 7.23, 5.78, 3.42};
  return std::nullopt;
}

std::optional<Scenario> builtin_scenario(const std::string& name) {
  if (name != "paper-free" && name != "paper-obstacle") return std::nullopt;
  Scenario s;
  s.name = name;
  s.robot.lengths = {1.0, 1.0, 0.5};
  s.robot.masses = {1.0, 1.0, 0.5};
  s.robot.torque_limits = {45.0, 20.0, 5.0};
  s.robot.gravity = 9.81;
  s.start.x = 0.0;
  s.start.y = 2.3;
  s.start.orientation = 80.0 * kPi / 180.0;
  s.start.elbow = Elbow::positive;
  s.goal_x = -2.0;
  s.goal_y = 0.0;
  s.goal_elbow = Elbow::positive;
  s.via_points = 1;
  s.via_angle = {-kPi, kPi};
  s.redundancy = {-kPi, kPi};
  s.via_velocity = {-kPi / 4, kPi / 4};
  s.segment_time = {0.1, 8.0};
  if (name == "paper-obstacle") {
    s.description = "Paper section 6, circular obstacle r = 0.35 m at (-0.5, 1.8)";
    s.obstacles.push_back({-0.5, 1.8, 0.35});
  } else {
    s.description = "Paper section 6, free workspace";
  }
  validate(s, "built-in scenario '" + name + "'");
  return s;
}

}  // namespace armplan
