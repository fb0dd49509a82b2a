#include "armplan/suite/suite.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>

#include "util/hash.hpp"
#include "util/numbers.hpp"
#include "util/rng.hpp"

namespace armplan {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kReach = 2.5;       // the paper arm's reach [m]
constexpr int kInstances = 5;        // per (family, parameter)
constexpr int kAttempts = 10000;     // draws before a generator gives up

struct Family {
  const char* name;
  std::vector<std::string> parameters;
};

const std::vector<Family>& families() {
  static const std::vector<Family> f = {
      {"obstacles", {"k1", "k2", "k3"}},
      {"arms", {"n2", "n3", "n4", "n5"}},
      {"via", {"m1-free", "m2-free", "m3-free", "m1-obstacle", "m2-obstacle", "m3-obstacle"}},
      {"payload", {"x1", "x2", "x3"}},
  };
  return f;
}

// Squared distance from (cx, cy) to the segment [a, b].
double distance2(double ax, double ay, double bx, double by, double cx, double cy) {
  const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  double u = len2 > 0 ? ((cx - ax) * dx + (cy - ay) * dy) / len2 : 0;
  u = std::clamp(u, 0.0, 1.0);
  const double px = ax + u * dx - cx, py = ay + u * dy - cy;
  return px * px + py * py;
}

// Smallest clearance between the posture's links and the circle (margin in).
double clearance(const Robot& r, const std::vector<double>& q, const Circle& c) {
  std::vector<Vec2<double>> p(r.dof());
  forward_kinematics(r, q.data(), p.data());
  double best = INFINITY, ax = 0, ay = 0;
  for (const Vec2<double>& b : p) {
    best = std::min(best, std::sqrt(distance2(ax, ay, b.x, b.y, c.x, c.y)) - c.radius);
    ax = b.x;
    ay = b.y;
  }
  return best;
}

// The goal postures over a grid of the redundancy genes (reachable ones).
std::vector<std::vector<double>> goal_postures(const Scenario& s) {
  const int n = s.robot.dof(), m = redundancy_count(n);
  std::vector<std::vector<double>> out;
  const int steps = m == 0 ? 1 : (m == 1 ? 72 : 24);
  const int total = m == 0 ? 1 : static_cast<int>(std::pow(steps, std::min(m, 2)));
  for (int k = 0; k < total; ++k) {
    std::vector<double> red(m, 0.0);
    int rest = k;
    for (int i = 0; i < std::min(m, 2); ++i) {
      const double u = (rest % steps + 0.5) / steps;
      rest /= steps;
      red[m - 1 - i] = s.redundancy.lower + u * (s.redundancy.upper - s.redundancy.lower);
    }
    std::vector<double> q(n);
    const double c = posture_from_task(s.robot, s.goal_x, s.goal_y, red.data(), s.goal_elbow, q.data());
    if (std::abs(c) <= 1.0) out.push_back(q);
  }
  return out;
}

// Whether the arm can hold posture q at rest (gravity torques within limits).
bool holdable(const Robot& r, const std::vector<double>& q) {
  const int n = r.dof();
  std::vector<double> zero(n, 0.0), tau(n);
  inverse_dynamics(r, q.data(), zero.data(), zero.data(), tau.data());
  for (int i = 0; i < n; ++i)
    if (std::abs(tau[i]) > r.torque_limits[i]) return false;
  return true;
}

bool validates(Scenario& s) {
  try {
    validate(s, "suite");
    return true;
  } catch (const InputError&) {
    return false;
  }
}

// Some goal posture is free of every obstacle and can be held at rest.
bool goal_possible(const Scenario& s) {
  for (const std::vector<double>& q : goal_postures(s)) {
    bool free = holdable(s.robot, q);
    for (const Circle& c : s.obstacles) free = free && clearance(s.robot, q, c) > 0.02;
    if (free) return true;
  }
  return false;
}

// The start posture and the base are clear of every obstacle.
bool start_clear(const Scenario& s) {
  for (const Circle& c : s.obstacles)
    if (std::hypot(c.x, c.y) < c.radius + 0.05 || clearance(s.robot, s.start_joints, c) < 0.05)
      return false;
  return true;
}

// A task drawn for the arm: a start posture by its joint angles (absolute
// angle of link 1 in [20, 160] deg, the others relative in [-70, 70] deg) with
// its tip in [0.35, 0.9] of the reach, and a goal point at [0.35, 0.85] of the
// reach in [-20, 200] deg, at least 0.6 of the reach from the start's tip;
// both holdable at rest, the goal possible given the obstacles.
void draw_task(Scenario& s, Rng& rng) {
  const Robot& r = s.robot;
  const int n = r.dof();
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    std::vector<double> q(n);
    q[0] = rng.uniform(20, 160) * kPi / 180;
    for (int i = 1; i < n; ++i) q[i] = rng.uniform(-70, 70) * kPi / 180;
    std::vector<Vec2<double>> p(n);
    forward_kinematics(r, q.data(), p.data());
    const double tip = std::hypot(p[n - 1].x, p[n - 1].y);
    if (tip < 0.35 * r.reach() || tip > 0.9 * r.reach() || p[n - 1].y < 0) continue;
    const double rho = rng.uniform(0.35, 0.85) * r.reach();
    const double theta = rng.uniform(-20, 200) * kPi / 180;
    Scenario t = s;
    t.start = PoseSpec{};
    t.start.joints = q;
    t.goal_x = rho * std::cos(theta);
    t.goal_y = rho * std::sin(theta);
    if (std::hypot(t.goal_x - p[n - 1].x, t.goal_y - p[n - 1].y) < 0.6 * r.reach()) continue;
    if (!validates(t) || !holdable(r, t.start_joints) || !start_clear(t) || !goal_possible(t))
      continue;
    s = t;
    return;
  }
  throw std::logic_error("suite: no task could be drawn for " + s.name);
}

// k circles in the sector the tip sweeps from the start to the goal.
void draw_obstacles(Scenario& s, int k, Rng& rng) {
  std::vector<Vec2<double>> p(s.robot.dof());
  forward_kinematics(s.robot, s.start_joints.data(), p.data());
  const double a0 = std::atan2(p.back().y, p.back().x), a1 = std::atan2(s.goal_y, s.goal_x);
  const double sweep = std::remainder(a1 - a0, 2 * kPi);  // the shorter way round
  for (int i = 0; i < k; ++i) {
    int attempt = 0;
    for (; attempt < kAttempts; ++attempt) {
      const double a = a0 + rng.uniform() * sweep;
      const double rho = rng.uniform(0.3, 0.95) * s.robot.reach();
      Circle c{rho * std::cos(a), rho * std::sin(a), rng.uniform(0.15, 0.4)};
      Scenario t = s;
      t.obstacles.push_back(c);
      if (start_clear(t) && goal_possible(t)) {
        s = t;
        break;
      }
    }
    if (attempt == kAttempts) throw std::logic_error("suite: no obstacle could be placed in " + s.name);
  }
}

Scenario paper_arm(const std::string& id, bool obstacle) {
  Scenario s = *builtin_scenario(obstacle ? "paper-obstacle" : "paper-free");
  s.name = id;
  return s;
}

// n equal links of total reach 2.5 m, 1 kg per metre at the tips, torque
// limits 1.5 times the gravity torque of the arm held out straight.
Robot equal_arm(int n) {
  Robot r;
  r.gravity = 9.81;
  for (int i = 0; i < n; ++i) {
    r.lengths.push_back(kReach / n);
    r.masses.push_back(kReach / n);
  }
  for (int i = 0; i < n; ++i) {
    double hold = 0;
    for (int k = i; k < n; ++k) hold += r.masses[k] * (k - i + 1) * (kReach / n);
    r.torque_limits.push_back(1.5 * r.gravity * hold);
  }
  return r;
}

std::string describe(const Scenario& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%d links, %d via point%s, %zu obstacle%s", s.robot.dof(),
                s.via_points, s.via_points == 1 ? "" : "s", s.obstacles.size(),
                s.obstacles.size() == 1 ? "" : "s");
  return buf;
}

// "family/parameter/instance" with a known family and parameter, instance 1..5.
bool parse_id(const std::string& id, std::string* family, std::string* parameter, int* instance) {
  const size_t a = id.find('/'), b = id.rfind('/');
  if (a == std::string::npos || a == b) return false;
  *family = id.substr(0, a);
  *parameter = id.substr(a + 1, b - a - 1);
  const auto k = parse_integer(id.substr(b + 1));
  if (!k || *k < 1 || *k > kInstances || id.substr(b + 1) != std::to_string(*k)) return false;
  *instance = static_cast<int>(*k);
  for (const Family& f : families())
    if (*family == f.name)
      for (const std::string& p : f.parameters)
        if (*parameter == p) return true;
  return false;
}

}  // namespace

std::string fingerprint(const std::string& text) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(text)));
  return buf;
}

std::vector<std::string> suite_names() { return {"armplan-v1"}; }

std::vector<SuiteEntry> suite_entries(const std::string& suite) {
  if (suite != "armplan-v1")
    throw InputError("unknown problem suite '" + suite + "' (known: armplan-v1)");
  std::vector<SuiteEntry> out = {{"paper/free", "paper", "free", 0},
                                 {"paper/obstacle", "paper", "obstacle", 0}};
  for (const Family& f : families())
    for (const std::string& p : f.parameters)
      for (int k = 1; k <= kInstances; ++k)
        out.push_back({std::string(f.name) + "/" + p + "/" + std::to_string(k), f.name, p, k});
  return out;
}

bool is_suite_instance(const std::string& id) {
  std::string f, p;
  int k;
  return id == "paper/free" || id == "paper/obstacle" || parse_id(id, &f, &p, &k);
}

Scenario suite_instance(const std::string& id) {
  if (id == "paper/free" || id == "paper/obstacle") {
    Scenario s = paper_arm(id, id == "paper/obstacle");
    s.description = "suite armplan-v1: the paper's case study (" + describe(s) + ")";
    validate(s, id);
    return s;
  }
  std::string family, parameter;
  int instance = 0;
  if (!parse_id(id, &family, &parameter, &instance))
    throw InputError("unknown suite instance '" + id +
                     "' (FAMILY/PARAMETER/1..5, e.g. obstacles/k2/3; armplan suite list)");
  Rng rng(fnv1a(id));
  Scenario s;
  if (family == "obstacles") {
    s = paper_arm(id, false);
    validate(s, id);
    draw_obstacles(s, parameter[1] - '0', rng);
  } else if (family == "arms") {
    s = paper_arm(id, false);
    s.robot = equal_arm(parameter[1] - '0');
    draw_task(s, rng);
  } else if (family == "via") {
    s = paper_arm(id, parameter.find("obstacle") != std::string::npos);
    s.via_points = parameter[1] - '0';
    draw_task(s, rng);
  } else {  // payload
    s = paper_arm(id, false);
    s.robot.masses.back() *= parameter[1] - '0';
    draw_task(s, rng);
  }
  s.name = id;
  s.description = "suite armplan-v1: " + family + " " + parameter + ", instance " +
                  std::to_string(instance) + " (" + describe(s) + ")";
  validate(s, id);
  return s;
}

}  // namespace armplan
