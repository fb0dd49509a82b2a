// Verification in continuous time: the dense grid, its worst points refined
// between the samples, and the dense samples of trajectory.csv.
#include "trajectory/sampling.hpp"

namespace armplan {
using namespace sampling;

Verification TrajectoryProblem::verify(const double* x) const {
  const Scenario& s = scenario_;
  const int n = layout_.joints;
  Verification v;
  const Decoded<double> d = decode(s, layout_, x);
  v.reachable = std::abs(d.elbow_cosine) <= 1.0;
  if (!v.reachable) return v;
  for (double t : d.durations)
    if (!(t > 0) || !std::isfinite(t)) return v;
  const Trajectory<double> traj = make_trajectory(layout_, d);
  v.peak_torque_ratio = 0;
  // Each channel (channels_at, clearance negated: every channel's worst is
  // its largest) along the grid; a sample that is a local maximum, with its
  // neighbours, is a candidate for refinement. A segment's first sample is
  // the previous segment's last: its value on this segment comes from
  // channels_at (the torque may jump at a via point).
  const int N = s.verify_samples_per_segment;
  const int channels = n + n * static_cast<int>(s.obstacles.size());
  struct Candidate {
    int segment, k, channel;
    double value;
  };
  std::vector<Candidate> candidates;
  std::vector<double> prev1(channels, -kInf), prev2(channels, -kInf), cur(channels), at0;
  int segment = -1, k = 0;
  auto step = [&](int sg) {  // cur holds sample k of segment sg
    for (int c = 0; c < channels; ++c) {
      if (k >= 2 && prev1[c] >= prev2[c] && prev1[c] >= cur[c])
        candidates.push_back({sg, k - 1, c, prev1[c]});
      prev2[c] = prev1[c];
      prev1[c] = cur[c];
    }
    ++k;
  };
  with_joints<double>(n, [&](auto JN) {
  for_each_state<JN.value>(s.robot, traj, N, true, [&](const auto& st) {
    ++v.samples;
    if (st.segment != segment) {
      segment = st.segment;
      k = 0;
      std::fill(prev1.begin(), prev1.end(), -kInf);
      std::fill(prev2.begin(), prev2.end(), -kInf);
      if (segment > 0) {
        channels_at(s, traj, n, segment, 0.0, at0);
        for (int c = 0; c < channels; ++c) cur[c] = c < n ? at0[c] : -at0[c];
        step(segment);
      }
    }
    for (int i = 0; i < n; ++i) {
      const double r = std::abs(st.tau[i]) / s.robot.torque_limits[i];
      cur[i] = r;
      if (r > v.peak_torque_ratio || !std::isfinite(r)) {
        v.peak_torque_ratio = r;
        v.peak_joint = i;
      }
    }
    for_each_link_obstacle(s.obstacles, st.p, n, [&](const Circle& ob, int o, int l, double d2) {
      const double c = std::sqrt(d2) - ob.radius;
      cur[n + o * n + l] = -c;
      v.min_clearance = std::min(v.min_clearance, c);
    });
    step(segment);
  });
  });
  // The candidates near their kind's worst, refined between their grid
  // neighbours.
  std::vector<double> ch;
  for (const Candidate& c : candidates) {
    const bool torque = c.channel < n;
    const double worst = torque ? v.peak_torque_ratio : -v.min_clearance;
    if (!std::isfinite(worst) || c.value < worst - (torque ? kRefineTorqueMargin : kRefineClearanceMargin))
      continue;
    const double h = traj.duration(c.segment) / (N - 1);
    const auto [t, value] = refined_max(
        [&](double tt) {
          channels_at(s, traj, n, c.segment, tt, ch);
          return torque ? ch[c.channel] : -ch[c.channel];
        },
        h * (c.k - 1), h * (c.k + 1));
    if (torque && value > v.peak_torque_ratio) {
      v.peak_torque_ratio = value;
      v.peak_joint = c.channel;
    }
    if (!torque) v.min_clearance = std::min(v.min_clearance, -value);
  }
  v.feasible = v.peak_torque_ratio <= 1.0 + s.torque_tolerance &&
               v.min_clearance >= s.clearance_tolerance - kContinuousClearanceSlack &&
               traj.total_duration() <= s.max_time * (1.0 + kDeadlineTolerance);
  return v;
}

std::vector<Sample> TrajectoryProblem::dense_samples(const double* x) const {
  const Scenario& s = scenario_;
  const int n = layout_.joints;
  std::vector<Sample> out;
  const Decoded<double> d = decode(s, layout_, x);
  if (!(std::abs(d.elbow_cosine) <= 1.0)) return out;
  const Trajectory<double> traj = make_trajectory(layout_, d);
  for_each_state<0>(s.robot, traj, s.verify_samples_per_segment, true, [&](const auto& st) {
    out.push_back({st.time, st.q, st.qd, st.qdd, st.tau, st.p[n - 1].x, st.p[n - 1].y});
  });
  return out;
}

}  // namespace armplan
