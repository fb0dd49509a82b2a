// The trajectory problem: its layout, constraint rows, criteria (the paper
// fitness on the criteria samples), scores and the collapsed start.
#include "armplan/trajectory/trajectory_problem.hpp"

#include "trajectory/sampling.hpp"

namespace armplan {
using namespace sampling;

TrajectoryProblem::TrajectoryProblem(Scenario scenario)
    : scenario_(checked(std::move(scenario))),
      layout_(layout_of(scenario_)),
      lower_(lower_bounds(scenario_)),
      upper_(upper_bounds(scenario_)) {}

int TrajectoryProblem::criteria_samples() const {
  return scenario_.samples_per_segment * (layout_.via_points + 1) - layout_.via_points;
}

ConstraintLayout TrajectoryProblem::constraint_layout() const {
  ConstraintLayout c;
  c.samples = criteria_samples();
  c.joints = layout_.joints;
  c.obstacles = static_cast<int>(scenario_.obstacles.size());
  c.deadline = std::isfinite(scenario_.max_time);
  return c;
}

int TrajectoryProblem::num_constraints() const {
  const ConstraintLayout rows = constraint_layout();
  return rows.size() + static_cast<int>(points_.size()) * rows.per_sample();
}

TrajectoryProblem::TrajectoryProblem(const TrajectoryProblem& base,
                                     std::vector<ConstraintPoint> points, int round,
                                     const Problem& charge)
    : scenario_(base.scenario_),
      layout_(base.layout_),
      lower_(base.lower_),
      upper_(base.upper_),
      points_(std::move(points)),
      round_(round),
      limit_scale_(base.limit_scale_),
      exchange_margin_(base.exchange_margin_) {
  charge_to(charge);
}

Plan TrajectoryProblem::plan(const double* x) const {
  Plan p;
  static_cast<Decoded<double>&>(p) = decode(scenario_, layout_, x);
  p.reachable = std::abs(p.elbow_cosine) <= 1.0;
  if (p.reachable) p.trajectory.emplace(make_trajectory(layout_, p));
  return p;
}

Criteria TrajectoryProblem::criteria(const double* x) const {
  const Scenario& s = scenario_;
  const int n = layout_.joints;
  Criteria c;
  const Decoded<double> d = decode(s, layout_, x);
  for (double t : d.durations) c.t_T += t;
  if (!(std::abs(d.elbow_cosine) <= 1.0)) {
    c.reachable = false;
    c.elbow_excess = std::abs(d.elbow_cosine) - 1.0;
    c.f_ot = c.f_q = c.f_c = c.f_f = kInf;
    return c;
  }
  const Trajectory<double> traj = make_trajectory(layout_, d);
  // The sums in locals (the compiler keeps them in registers; in `c`, the
  // caller's memory, every store could overwrite the scenario's constants).
  double f_ot = 0, f_q = 0, f_c = 0, penetration = 0;
  bool collision = false;
  Vec2<double> tip_prev{};
  double worst_over = -kInf;  // max of |tau_i| - (1 + tol) tau_i,max
  // The tip's steps, their lengths summed in order a few at a time: the
  // library's hypot calls together, not in the middle of the sample's work.
  constexpr int kSteps = 32;
  double step_x[kSteps], step_y[kSteps];
  int steps = 0;
  auto add_steps = [&] {
    for (int k = 0; k < steps; ++k) f_c += std::hypot(step_x[k], step_y[k]);
    steps = 0;
  };
  with_joints<double>(n, [&](auto N) {
  // Torque limits and their tolerated excess in locals too.
  detail::Values<double, N.value> limit, slack;
  detail::size_to<double, N.value>(limit, n);
  detail::size_to<double, N.value>(slack, n);
  for (int i = 0; i < n; ++i) {
    limit[i] = s.robot.torque_limits[i];
    slack[i] = s.torque_tolerance * limit[i];
  }
  for_each_state<N.value>(s.robot, traj, s.samples_per_segment, true, [&](const auto& st) {
    for (int i = 0; i < n; ++i) {
      const double excess = std::abs(st.tau[i]) - limit[i];
      f_ot += std::max(0.0, excess);
      worst_over = std::max(worst_over, excess - slack[i]);
    }
    if (!st.first) {
      for (int i = 0; i < n; ++i) f_q += std::abs(st.q[i] - st.q_prev[i]);
      step_x[steps] = st.p[n - 1].x - tip_prev.x;
      step_y[steps] = st.p[n - 1].y - tip_prev.y;
      if (++steps == kSteps) add_steps();
    }
    for_each_link_obstacle(s.obstacles, st.p, n, [&](const Circle& ob, int, int, double d2) {
      if (d2 < ob.radius * ob.radius) {
        collision = true;
        penetration += ob.radius - std::sqrt(d2);
      }
    });
    tip_prev = st.p[n - 1];
  });
  });
  add_steps();
  c.f_ot = f_ot;
  c.f_q = f_q;
  c.f_c = f_c;
  c.collision = collision;
  c.penetration = penetration;
  c.torque_over = worst_over > 0;
  const double* w = s.weights;
  c.f_f = w[0] * c.f_ot + w[1] * c.f_q + w[2] * c.f_c + w[3] * c.t_T;
  c.fitness = c.collision ? kInf : c.f_f;
  return c;
}

int TrajectoryProblem::simd_lanes() const { return simd::lanes(simd::best_arch()); }

void TrajectoryProblem::evaluate_scores(const double* const* xs, int count, Score* out) const {
  simd::scores(*this, simd::best_arch(), xs, count, out);
}

double TrajectoryProblem::evaluate_fitness(const double* x) const {
  return criteria(x).fitness;
}

Score TrajectoryProblem::score_of(const Criteria& c) const {
  return {c.fitness, std::isfinite(c.fitness) && !c.torque_over};
}

Score TrajectoryProblem::evaluate_score(const double* x) const { return score_of(criteria(x)); }

std::string TrajectoryProblem::gene_name(int i) const {
  const std::vector<std::string> names = gene_names(scenario_);
  return i >= 0 && i < static_cast<int>(names.size()) ? names[i] : Problem::gene_name(i);
}

double TrajectoryProblem::evaluate_penalized(const double* x, Score* score) const {
  const Criteria c = criteria(x);
  *score = score_of(c);
  if (std::isfinite(c.fitness)) return c.fitness;
  if (!c.reachable) return 1e4 * (1.0 + c.elbow_excess);
  return 1e3 + c.f_f + 1e3 * c.penetration;
}

std::vector<Collapsible::Pin> TrajectoryProblem::collapsed_start() const {
  if (layout_.via_points < 1) return {};
  std::vector<Pin> pins;
  for (int j = 0; j < layout_.joints; ++j) {
    const double q = scenario_.start_joints[j];
    if (!(q >= lower_[j] && q <= upper_[j])) return {};
    pins.push_back({j, q});
  }
  pins.push_back({layout_.times(), lower_[layout_.times()]});
  return pins;
}

}  // namespace armplan
