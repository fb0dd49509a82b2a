// The smooth constrained form: its rows' layout, its values (double and Jet),
// its derivatives by the derivative kernel or by Jets, the worst row.
#include "trajectory/sampling.hpp"

namespace armplan {
using namespace sampling;

template <typename T>
void TrajectoryProblem::point_rows(const Trajectory<T>& traj, T* out) const {
  const Scenario& s = scenario_;
  const int n = layout_.joints;
  std::vector<T> q(n), qd(n), qdd(n), tau(n);
  std::vector<Vec2<T>> p(n);
  for (const ConstraintPoint& pt : points_) {
    const T t = traj.duration(pt.segment) * pt.u;
    traj.evaluate(pt.segment, t, q.data(), qd.data(), qdd.data());
    kinematics_dynamics<T>(s.robot, q.data(), qd.data(), qdd.data(), p.data(), tau.data());
    instant_rows<T>(s, n, tau, p, out);
    out += constraint_layout().per_sample();
  }
}

const char* to_string(ConstraintLayout::Block b) {
  switch (b) {
    case ConstraintLayout::Block::torque: return "torque";
    case ConstraintLayout::Block::clearance: return "clearance";
    case ConstraintLayout::Block::reach: return "reach";
    case ConstraintLayout::Block::deadline: return "deadline";
  }
  return "unknown";
}

ConstraintLayout::Row ConstraintLayout::describe(int row) const {
  Row r;
  if (deadline && row == deadline_row()) {
    r.block = Block::deadline;
    return r;
  }
  if (row < 0 || row >= reach()) return r;  // the reach row (or out of range)
  r.sample = row / per_sample();
  const int k = row % per_sample();
  if (k < joints) {
    r.block = Block::torque;
    r.joint = k;
  } else {
    r.block = Block::clearance;
    r.obstacle = (k - joints) / joints;
    r.link = (k - joints) % joints;
  }
  return r;
}

std::string ConstraintLayout::describe_text(int row) const {
  const Row r = describe(row);
  std::string s = to_string(r.block);
  if (r.sample >= 0) s += ", sample " + std::to_string(r.sample + 1);
  if (r.joint >= 0) s += ", joint " + std::to_string(r.joint + 1);
  if (r.obstacle >= 0)
    s += ", obstacle " + std::to_string(r.obstacle + 1) + ", link " + std::to_string(r.link + 1);
  return s;
}

// Smooth form: F = b2 sum sabs(dq) + b3 sum chord + b4 t_T with
// sabs(d) = sqrt(d^2 + e^2) - e and chord = sqrt(dx^2 + dy^2 + e^2) - e
// (e = scenario.smoothing); constraints, all <= 0, in this order per sample:
// (tau_i / ((1 - torque_margin) tau_i,max))^2 - 1 for each joint, then
// 1 - d^2 / (r + clearance_margin)^2 for each obstacle and link (d: distance
// from the obstacle's centre to the link segment); last, the reach constraint
// c^2 - 1 on the cosine of the final posture's elbow.
template <typename T>
// Flattened: every Jet operation inlined (Eigen's otherwise stay calls).
// positions (double only, when not null): every sample's joint end points
// appended, [sample][joint][x, y].
[[gnu::flatten]] void TrajectoryProblem::smooth_value(const T* x, T* objective, T* constraints,
                                                      std::vector<double>* positions) const {
  using std::sqrt;
  const Scenario& s = scenario_;
  const int n = layout_.joints;
  const double e = s.smoothing;
  const double e2 = e * e;
  const Decoded<T> d = decode(s, layout_, x);
  const Trajectory<T> traj = make_trajectory(layout_, d);
  const ConstraintLayout rows = constraint_layout();
  Vec2<T> tip_prev{};
  T travel(0.0), length(0.0);
  int sample = 0;
  with_joints<T>(n, [&](auto N) {
  for_each_state<N.value>(s.robot, traj, s.samples_per_segment, constraints != nullptr,
                          [&](const auto& st) {
    if (!st.first) {
      for (int i = 0; i < n; ++i) {
        const T dq = st.q[i] - st.q_prev[i];
        travel += sqrt(dq * dq + e2) - e;
      }
      const T dx = st.p[n - 1].x - tip_prev.x, dy = st.p[n - 1].y - tip_prev.y;
      length += sqrt(dx * dx + dy * dy + e2) - e;
    }
    if (constraints) instant_rows<T>(s, n, st.tau, st.p, constraints + rows.torque(sample, 0));
    if constexpr (std::is_same_v<T, double>) {
      if (positions)
        for (int k = 0; k < n; ++k) {
          positions->push_back(st.p[k].x);
          positions->push_back(st.p[k].y);
        }
    }
    tip_prev = st.p[n - 1];
    ++sample;
  });
  });
  if (constraints) {
    constraints[rows.reach()] = d.elbow_cosine * d.elbow_cosine - 1.0;
    if (rows.deadline) constraints[rows.deadline_row()] = traj.total_duration() / s.max_time - 1.0;
    if (!points_.empty()) point_rows<T>(traj, constraints + rows.size());
  }
  *objective = s.weights[1] * travel + s.weights[2] * length +
               s.weights[3] * traj.total_duration();
}

WorstConstraint TrajectoryProblem::worst_constraint(const double* x) const {
  double objective;
  std::vector<double> c(num_constraints());
  smooth_value<double>(x, &objective, c.data());
  WorstConstraint w;
  for (int r = 0; r < static_cast<int>(c.size()); ++r)
    if (c[r] > w.value || w.row < 0) w = {r, c[r]};
  return w;
}

// The chain rule of smooth_value written out (smooth_tangents_impl.hpp says
// how), one chunk of directions at a time (tangents::width_for: all of them
// up to 24 genes): the trajectory's coefficients and durations differentiated
// by Jets here (kJetWidth directions at a time, once per segment and joint:
// cheap), the per-sample work in the kernel, in doubles, along the whole
// chunk at once. The same derivatives as smooth_autodiff's to rounding
// (tests/gradient_test.cpp).
void TrajectoryProblem::smooth_tangents(simd::Arch arch, const double* x,
                                        const std::vector<double>& positions, double* gradient,
                                        double* jacobian, int width) const {
  const Scenario& s = scenario_;
  const int n = layout_.joints;
  const int dim = dimension();
  if (width != 0 && std::find(std::begin(tangents::kWidths), std::end(tangents::kWidths), width) ==
                        std::end(tangents::kWidths))
    throw std::invalid_argument("smooth_derivatives: width " + std::to_string(width) +
                                " (expected one of smooth_tangents.hpp's kWidths or 0)");
  const int W = width == 0 ? tangents::width_for(dim) : width;
  const Decoded<double> d = decode(s, layout_, x);
  const Trajectory<double> traj = make_trajectory(layout_, d);
  const int segments = traj.segments();
  std::vector<double> coefficients, derivatives, durations, limits, obstacles;
  for (int sg = 0; sg < segments; ++sg) {
    durations.push_back(traj.duration(sg));
    for (int j = 0; j < n; ++j) {
      for (double c : traj.coefficients(sg, j)) coefficients.push_back(c);
      for (double e : traj.derivatives(sg, j)) derivatives.push_back(e);
    }
  }
  for (int i = 0; i < n; ++i) limits.push_back((1.0 - s.torque_margin) * s.robot.torque_limits[i]);
  for (const Circle& ob : s.obstacles)
    for (double v : {ob.x, ob.y, ob.radius + s.clearance_margin}) obstacles.push_back(v);
  std::vector<double> coefficient_tangents(static_cast<size_t>(segments) * n * 6 * W),
      duration_tangents(static_cast<size_t>(segments) * W);
  tangents::Input in;
  in.joints = n;
  in.segments = segments;
  in.per_segment = s.samples_per_segment;
  in.dim = dim;
  in.stride = W;
  in.dynamics = jacobian != nullptr;
  in.positions = positions.data();
  in.coefficients = coefficients.data();
  in.derivatives = derivatives.data();
  in.durations = durations.data();
  in.coefficient_tangents = coefficient_tangents.data();
  in.duration_tangents = duration_tangents.data();
  in.masses = s.robot.masses.data();
  in.limits = limits.data();
  in.gravity = s.robot.gravity;
  in.obstacles = obstacles.data();
  in.obstacle_count = static_cast<int>(s.obstacles.size());
  in.smoothing = s.smoothing;
  in.weights = s.weights;
  const ConstraintLayout rows = constraint_layout();
  std::vector<Jet> xj(dim);
  std::vector<Jet> pj(jacobian && !points_.empty()
                          ? static_cast<size_t>(num_constraints() - rows.size())
                          : 0);
  for (int c0 = 0; c0 < dim; c0 += W) {
    in.c0 = c0;
    in.width = std::min(W, dim - c0);
    // The padding lanes of a last, narrower chunk: 0 (lanes are independent;
    // no stale values from the chunk before).
    if (in.width < W) {
      std::fill(coefficient_tangents.begin(), coefficient_tangents.end(), 0.0);
      std::fill(duration_tangents.begin(), duration_tangents.end(), 0.0);
    }
    for (int j0 = c0; j0 < c0 + in.width; j0 += kJetWidth) {
      const int jw = std::min(kJetWidth, c0 + in.width - j0);
      const int lane = j0 - c0;
      for (int i = 0; i < dim; ++i) {
        xj[i] = Jet(x[i]);
        if (i >= j0 && i < j0 + jw) xj[i].v[i - j0] = 1.0;
      }
      const Decoded<Jet> dj = decode(s, layout_, xj.data());
      const Trajectory<Jet> tj = make_trajectory(layout_, dj);
      for (int sg = 0; sg < segments; ++sg) {
        for (int i = 0; i < jw; ++i) duration_tangents[sg * W + lane + i] = tj.duration(sg).v[i];
        for (int j = 0; j < n; ++j) {
          double* ct = coefficient_tangents.data() + (static_cast<std::ptrdiff_t>(sg) * n + j) * 6 * W;
          int k = 0;
          for (const Jet& c : tj.coefficients(sg, j)) {
            for (int i = 0; i < jw; ++i) ct[k * W + lane + i] = c.v[i];
            ++k;
          }
        }
      }
      if (jacobian) {
        const Jet& ec = dj.elbow_cosine;
        for (int i = 0; i < jw; ++i)
          jacobian[static_cast<std::ptrdiff_t>(rows.reach()) * dim + j0 + i] = 2.0 * ec.a * ec.v[i];
        if (rows.deadline)  // t_T / max_time - 1: 1 / max_time for each segment time
          for (int i = 0; i < jw; ++i) {
            const int gene = j0 + i;
            const bool time = gene >= layout_.times() && gene < layout_.times() + segments;
            jacobian[static_cast<std::ptrdiff_t>(rows.deadline_row()) * dim + gene] =
                time ? 1.0 / s.max_time : 0.0;
          }
        // The added points' rows (a few): by the Jets themselves.
        if (!pj.empty()) {
          point_rows<Jet>(tj, pj.data());
          for (size_t r = 0; r < pj.size(); ++r)
            for (int i = 0; i < jw; ++i)
              jacobian[(static_cast<std::ptrdiff_t>(rows.size()) + r) * dim + j0 + i] = pj[r].v[i];
        }
      }
    }
    double g[tangents::kMaxWidth];
    tangents::run(arch, in, g, jacobian);
    if (gradient)
      for (int i = 0; i < in.width; ++i) gradient[c0 + i] = g[i];
  }
}

void TrajectoryProblem::evaluate_smooth(const double* x, double* objective,
                                        double* gradient, double* constraints,
                                        double* jacobian) const {
  if (!gradient && !jacobian) {
    smooth_value<double>(x, objective, constraints);
    return;
  }
  smooth_derivatives(simd::best_arch(), x, objective, gradient, constraints, jacobian);
}

void TrajectoryProblem::smooth_derivatives(simd::Arch arch, const double* x, double* objective,
                                           double* gradient, double* constraints,
                                           double* jacobian, int width) const {
  // The values (and the joint end points the derivatives need: no second
  // sincos) by the value code, then the derivatives.
  std::vector<double> positions;
  positions.reserve(static_cast<size_t>(criteria_samples()) * layout_.joints * 2);
  smooth_value<double>(x, objective, constraints, &positions);
  smooth_tangents(arch, x, positions, gradient, jacobian, width);
}

void TrajectoryProblem::smooth_autodiff(const double* x, double* objective,
                                        double* gradient, double* constraints,
                                        double* jacobian) const {
  const int dim = dimension();
  const int m = num_constraints();
  if (!gradient && !jacobian) {
    smooth_value<double>(x, objective, constraints);
    return;
  }
  // Forward mode in chunks of kJetWidth directions.
  std::vector<Jet> xj(dim), cj(constraints || jacobian ? m : 0);
  Jet* cptr = cj.empty() ? nullptr : cj.data();
  for (int c0 = 0; c0 < dim; c0 += kJetWidth) {
    for (int i = 0; i < dim; ++i) {
      xj[i] = Jet(x[i]);
      if (i >= c0 && i < c0 + kJetWidth) xj[i].v[i - c0] = 1.0;
    }
    Jet f;
    smooth_value<Jet>(xj.data(), &f, cptr);
    const int width = std::min(kJetWidth, dim - c0);
    if (c0 == 0) {
      *objective = f.a;
      if (constraints)
        for (int r = 0; r < m; ++r) constraints[r] = cj[r].a;
    }
    if (gradient)
      for (int k = 0; k < width; ++k) gradient[c0 + k] = f.v[k];
    if (jacobian)
      for (int r = 0; r < m; ++r)
        for (int k = 0; k < width; ++k) jacobian[r * dim + c0 + k] = cj[r].v[k];
  }
}

}  // namespace armplan
