// The exchange method of the trajectory problem: the points between the
// samples where a torque or clearance row is worst, and the views with
// their rows added.
#include "trajectory/sampling.hpp"

namespace armplan {
using namespace sampling;

void TrajectoryProblem::add_exchange_margin() {
  if (exchange_margin_) return;
  scenario_.clearance_margin += kExchangeClearanceMargin;
  exchange_margin_ = true;
}

std::unique_ptr<Problem> TrajectoryProblem::tightened() const {
  const double margin = kTightenedTorqueMargin;
  std::unique_ptr<TrajectoryProblem> view(new TrajectoryProblem(*this, points_, round_, *this));
  view->scenario_.torque_margin = 1.0 - (1.0 - scenario_.torque_margin) * (1.0 - margin);
  view->limit_scale_ = limit_scale_ * (1.0 - margin);
  return view;
}

std::vector<ConstraintPoint> TrajectoryProblem::exchange_points(const double* x, bool exact) const {
  const Scenario& s = scenario_;
  const int n = layout_.joints;
  const Decoded<double> d = decode(s, layout_, x);
  if (!(std::abs(d.elbow_cosine) <= 1.0)) return {};
  for (double t : d.durations)
    if (!(t > 0) || !std::isfinite(t)) return {};
  const Trajectory<double> traj = make_trajectory(layout_, d);
  const int N = s.verify_samples_per_segment, S = s.samples_per_segment;
  const int per_sample = constraint_layout().per_sample();
  // Each row's value on the grid of one segment, g > 0 over its limit:
  // |tau| / tau_max - (1 + slack) and clearance_tolerance - clearance.
  std::vector<std::vector<double>> g(per_sample, std::vector<double>(N));
  const double slack = exact ? std::min(s.torque_tolerance, kExchangeTorqueSlack) : s.torque_tolerance;
  std::vector<ConstraintPoint> found;
  std::vector<double> ch;
  // Clearance row r's value at local time t of a segment (continuous time).
  auto g_at = [&](int segment, int r, double t) {
    channels_at(s, traj, n, segment, t, ch);
    return s.clearance_tolerance - ch[r];
  };
  // The instants of a segment the smooth form constrains already (its
  // criteria samples and this view's points), as fractions u, sorted.
  auto constrained = [&](int segment) {
    std::vector<double> u;
    for (int j = 0; j < S; ++j) u.push_back(static_cast<double>(j) / (S - 1));
    for (const ConstraintPoint& pt : points_)
      if (pt.segment == segment) u.push_back(pt.u);
    std::sort(u.begin(), u.end());
    return u;
  };
  const double lattice = static_cast<double>(N - 1) * kInstantLattice, step = 0.5 / lattice;
  auto snap = [&](double u) { return std::clamp(std::round(u * lattice) / lattice, 0.0, 1.0); };
  auto constrained_near = [&](const std::vector<double>& fixed, double u) {
    const auto right_of = std::upper_bound(fixed.begin(), fixed.end(), u);
    return (right_of != fixed.end() && *right_of - u < step) ||
           (right_of != fixed.begin() && u - *(right_of - 1) < step);
  };
  auto collect = [&](int segment, int first) {
    const double h = traj.duration(segment) / (N - 1);
    const std::vector<double> fixed = constrained(segment);
    std::vector<double> add;  // fractions u
    for (int r = 0; r < per_sample; ++r) {
      const std::vector<double>& v = g[r];
      const bool torque = r < n;
      for (int k = first; k < N; ++k) {
        if (!(v[k] > (torque ? 0.0 : -kRefineClearanceMargin))) continue;
        const bool left = k == first || v[k] >= v[k - 1];
        const bool right = k + 1 == N || v[k] > v[k + 1];
        if (!left || !right) continue;
        if (torque) {
          // A torque over its limit at a grid sample: that sample (its
          // limit is met to 1e-5 there, and the grid misses ~1e-7; runs
          // share such rows).
          const double u = static_cast<double>(k) / (N - 1);
          if (!constrained_near(fixed, u)) add.push_back(u);
          continue;
        }
        // A clearance: its true minimum near the sample (between its
        // neighbours, on the fine lattice), if below the tolerance by more
        // than kContinuousClearanceSlack, and the midpoints between it and
        // the constrained instants on either side (the gaps there
        // quartered), so that a link sliding along an obstacle, its limit
        // active over an interval, meets it within 1e-9 m in a round or two.
        double t = h * k, value = v[k];
        if (k > first && k + 1 < N)
          std::tie(t, value) =
              refined_max([&](double tt) { return g_at(segment, r, tt); }, h * (k - 1), h * (k + 1));
        if (!(value > kContinuousClearanceSlack)) continue;
        const double u = snap(t / traj.duration(segment));
        if (constrained_near(fixed, u)) continue;
        const auto right_of = std::upper_bound(fixed.begin(), fixed.end(), u);
        const double ur = right_of == fixed.end() ? 1.0 : *right_of;
        const double ul = right_of == fixed.begin() ? 0.0 : *(right_of - 1);
        for (double w : {snap(0.5 * (ul + u)), u, snap(0.5 * (u + ur))}) add.push_back(w);
      }
    }
    std::sort(add.begin(), add.end());
    for (double u : add) {
      if (!found.empty() && found.back().segment == segment && u - found.back().u < step) continue;
      if (constrained_near(fixed, u)) continue;
      found.push_back({segment, u});
    }
  };
  int segment = 0, k = 0;
  for_each_state<0>(s.robot, traj, N, true, [&](const auto& st) {
    if (st.segment != segment) {
      collect(segment, segment == 0 ? 0 : 1);
      segment = st.segment;
      k = 1;  // a via point is the previous segment's last sample
    }
    for (int i = 0; i < n; ++i)
      g[i][k] = std::abs(st.tau[i]) / (limit_scale_ * s.robot.torque_limits[i]) - (1.0 + slack);
    for_each_link_obstacle(s.obstacles, st.p, n, [&](const Circle& ob, int o, int l, double d2) {
      g[n + o * n + l][k] = s.clearance_tolerance - (std::sqrt(d2) - ob.radius);
    });
    ++k;
  });
  collect(segment, segment == 0 ? 0 : 1);
  return found;
}

std::unique_ptr<Problem> TrajectoryProblem::exchange(const double* x, bool exact) const {
  if (round_ >= scenario_.exchange_rounds) return nullptr;
  std::vector<ConstraintPoint> found = exchange_points(x, exact);
  if (found.empty()) return nullptr;
  std::vector<ConstraintPoint> points = points_;
  points.insert(points.end(), found.begin(), found.end());
  // The rounds' views are charged to the problem the rounds started from
  // (this problem or a with_rows_of view), which a run observes.
  const Problem& start = round_ == 0 ? static_cast<const Problem&>(*this) : *charged();
  std::unique_ptr<TrajectoryProblem> view(
      new TrajectoryProblem(*this, std::move(points), round_ + 1, start));
  view->add_exchange_margin();
  return view;
}

std::unique_ptr<Problem> TrajectoryProblem::with_rows_of(const std::vector<const Problem*>& from,
                                                        const std::vector<const double*>& near,
                                                        double within) const {
  std::vector<ConstraintPoint> points;
  for (const Problem* p : from) {
    const auto* view = dynamic_cast<const TrajectoryProblem*>(p);
    if (!view || &view->owner() != &owner())
      throw std::logic_error("with_rows_of: a view of another problem");
    for (const ConstraintPoint& pt : view->points_)
      if (std::find(points_.begin(), points_.end(), pt) == points_.end() &&
          std::find(points.begin(), points.end(), pt) == points.end())
        points.push_back(pt);
  }
  if (!near.empty() && !points.empty()) {
    // The rows of the candidate points at each of `near` (uncounted).
    // (A view of the plain problem with only the candidates: their rows
    // follow the samples' and the reach row.)
    TrajectoryProblem probe(*this, points, 0, owner());
    probe.add_exchange_margin();  // the rows as the view made of them has them
    const int first = probe.constraint_layout().size(), per = probe.constraint_layout().per_sample();
    std::vector<double> c(probe.num_constraints());
    std::vector<char> keep(points.size(), 0);
    for (const double* x : near) {
      double f;
      probe.smooth_value<double>(x, &f, c.data());
      for (size_t j = 0; j < points.size(); ++j)
        for (int r = 0; r < per; ++r)
          if (c[first + j * per + r] >= -within) keep[j] = 1;
    }
    std::vector<ConstraintPoint> kept;
    for (size_t j = 0; j < points.size(); ++j)
      if (keep[j]) kept.push_back(points[j]);
    points = std::move(kept);
  }
  if (points.empty()) return nullptr;
  points.insert(points.begin(), points_.begin(), points_.end());
  std::unique_ptr<TrajectoryProblem> view(
      new TrajectoryProblem(*this, std::move(points), 0, owner()));
  view->add_exchange_margin();
  return view;
}

}  // namespace armplan
