// The sampling kernel of the trajectory problem, shared by its parts
// (criteria, verification, exchange, retiming, smooth form): the decoded
// chromosome, the trajectory, the visit of every sample's state
// (for_each_state: kinematics and, when asked, Newton-Euler torques, unrolled
// for 2, 3 and 4 joints), every (obstacle, link) pair's distance, the
// channels (torque ratios, clearances) at an instant and their refinement
// between samples. Internal to trajectory/.
#pragma once

#include <boost/math/tools/minima.hpp>
#include <ceres/jet.h>
#include <algorithm>
#include <iterator>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <tuple>
#include <type_traits>

#include "armplan/trajectory/trajectory_problem.hpp"
#include "model/arm_kernel.hpp"
#include "trajectory/simd_fitness.hpp"
#include "trajectory/smooth_tangents.hpp"
#include "model/scalar.hpp"

namespace armplan::sampling {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename T>
Decoded<T> decode(const Scenario& s, const Layout& L, const T* x) {
  const int n = L.joints, mp = L.via_points;
  Decoded<T> d;
  for (double q : s.start_joints) d.q_start.push_back(T(q));
  d.q_via.assign(x + L.angles(), x + L.angles() + n * mp);
  d.qd_via.assign(x + L.velocities(), x + L.velocities() + n * mp);
  d.durations.assign(x + L.times(), x + L.times() + mp + 1);
  d.q_final.resize(n);
  d.elbow_cosine = posture_from_task(s.robot, T(s.goal_x), T(s.goal_y), x + L.redundancy(),
                                     s.goal_elbow, d.q_final.data());
  return d;
}

template <typename T>
Trajectory<T> make_trajectory(const Layout& L, const Decoded<T>& d) {
  return Trajectory<T>(L.joints, L.via_points, d.q_start.data(), d.q_via.data(),
                       d.qd_via.data(), d.q_final.data(), d.durations.data());
}

// Visits `per_segment` samples uniform in time on each segment, end points
// included, a via point visited once: fn(segment, local t, global t).
template <typename T, typename Fn>
void for_each_sample(const Trajectory<T>& traj, int per_segment, Fn&& fn) {
  T offset(0.0);
  for (int s = 0; s < traj.segments(); ++s) {
    const T& d = traj.duration(s);
    for (int k = (s == 0 ? 0 : 1); k < per_segment; ++k) {
      const T t = d * (static_cast<double>(k) / (per_segment - 1));
      fn(s, t, offset + t);
    }
    offset += d;
  }
}

// The state of the arm at one sample; N: joints known at compile time (0: any).
template <typename T, int N>
struct SampleState {
  int segment = 0;
  T t{}, time{};                       // local time on the segment, global time
  detail::Values<T, N> q, qd, qdd, tau;  // tau: only when dynamics were asked for
  detail::Values<Vec2<T>, N> p;        // joint end points p_1..p_n
  detail::Values<T, N> q_prev;         // q at the previous sample (when !first)
  bool first = true;                   // the first sample of the trajectory
};

// for_each_state for double and a joint count known at compile time, in
// blocks of samples of one segment: the polynomials of each joint over the
// block (its coefficients kept in registers), then every sine and cosine of
// the block (the library calls together), then the kinematics, dynamics and
// fn sample by sample with no call of the kernel's own in between. The same
// expressions in the same order as the sample-by-sample path: the same bits.
template <int N, typename Fn>
[[gnu::always_inline]] inline void for_each_state_blocked(const Robot& robot, const Trajectory<double>& traj, int per_segment,
                            bool dynamics, Fn&& fn) {
  constexpr int kBlock = 16;
  std::array<double, N> lengths, masses;
  std::copy_n(robot.lengths.begin(), N, lengths.begin());
  std::copy_n(robot.masses.begin(), N, masses.begin());
  const detail::ArmConstants arm{N, lengths.data(), masses.data(), robot.gravity};
  SampleState<double, N> st;
  double tb[kBlock];
  // Sample-major (a sample's n values together), the sines and cosines
  // link-major (the calls write them in place).
  std::array<double, N> qb[kBlock], qdb[kBlock], qddb[kBlock];
  double sb[N][kBlock], cb[N][kBlock];
  double offset = 0.0;
  const int segments = traj.segments();
  for (int sg = 0; sg < segments; ++sg) {
    const double d = traj.duration(sg);
    const bool quintic = sg + 1 == segments;
    for (int k0 = (sg == 0 ? 0 : 1); k0 < per_segment; k0 += kBlock) {
      const int m = std::min(kBlock, per_segment - k0);
      for (int b = 0; b < m; ++b)
        tb[b] = d * (static_cast<double>(k0 + b) / (per_segment - 1));
      for (int j = 0; j < N; ++j) {
        const std::array<double, 6> c = traj.coefficients(sg, j);
        const std::array<double, 5> e = traj.derivatives(sg, j);
        auto run = [&](auto quintic_c, auto dynamics_c) {
          for (int b = 0; b < m; ++b)
            Trajectory<double>::joint_polynomial<quintic_c.value>(
                c, e, tb[b], &qb[b][j], dynamics_c.value ? &qdb[b][j] : nullptr,
                dynamics_c.value ? &qddb[b][j] : nullptr);
        };
        if (quintic)
          dynamics ? run(std::true_type{}, std::true_type{}) : run(std::true_type{}, std::false_type{});
        else
          dynamics ? run(std::false_type{}, std::true_type{}) : run(std::false_type{}, std::false_type{});
      }
      for (int b = 0; b < m; ++b) detail::link_sin_cos<N>(N, qb[b].data(), &sb[0][b], &cb[0][b], kBlock);
      for (int b = 0; b < m; ++b) {
        st.segment = sg;
        st.t = tb[b];
        st.time = offset + tb[b];
        st.q = qb[b];
        double sn[N], cs[N];
        for (int j = 0; j < N; ++j) {
          sn[j] = sb[j][b];
          cs[j] = cb[j][b];
        }
        if (dynamics) {
          st.qd = qdb[b];
          st.qdd = qddb[b];
          detail::arm_state_from_angles<N, true>(arm, sn, cs, st.qd.data(), st.qdd.data(),
                                                 st.p.data(), st.tau.data());
        } else {
          detail::arm_state_from_angles<N, false, double>(arm, sn, cs, nullptr, nullptr,
                                                          st.p.data(), nullptr);
        }
        fn(st);
        st.q_prev = st.q;
        st.first = false;
      }
    }
    offset += d;
  }
}

// The one sampling kernel: `per_segment` samples per segment (for_each_sample)
// with the trajectory, the forward kinematics and, when `dynamics`, the
// inverse dynamics evaluated; fn(const SampleState<T, N>&). Criteria,
// verification, dense samples and the smooth form are reductions over it.
template <int N, typename T, typename Fn>
[[gnu::always_inline]] inline void for_each_state(const Robot& robot, const Trajectory<T>& traj, int per_segment,
                    bool dynamics, Fn&& fn) {
  if constexpr (std::is_same_v<T, double> && N > 0) {
    for_each_state_blocked<N>(robot, traj, per_segment, dynamics, fn);
    return;
  }
  const int n = traj.joints();
  SampleState<T, N> st;
  for (auto* v : {&st.q, &st.qd, &st.qdd, &st.tau, &st.q_prev}) detail::size_to<T, N>(*v, n);
  detail::size_to<Vec2<T>, N>(st.p, n);
  for_each_sample(traj, per_segment, [&](int seg, const T& t, const T& time) {
    st.segment = seg;
    st.t = t;
    st.time = time;
    if (dynamics)
      traj.template evaluate<N>(seg, t, st.q.data(), st.qd.data(), st.qdd.data());
    else
      traj.template evaluate<N>(seg, t, st.q.data(), nullptr, nullptr);
    if constexpr (std::is_same_v<T, double>) {
      if (dynamics)
        detail::arm_state<N, true>(robot, st.q.data(), st.qd.data(), st.qdd.data(), st.p.data(),
                                   st.tau.data());
      else
        detail::arm_state<N, false, T>(robot, st.q.data(), nullptr, nullptr, st.p.data(), nullptr);
    } else {
      // Out of line for a Jet (flattened in robot.cpp): inlined into the
      // sampling loops, GCC's inlining limits left Eigen's Jet operations as
      // calls (4.6x slower); with smooth_value flattened it was 10% slower
      // than this.
      kinematics_dynamics(robot, st.q.data(), st.qd.data(), st.qdd.data(), st.p.data(),
                          dynamics ? st.tau.data() : nullptr);
    }
    fn(st);
    st.q_prev = st.q;
    st.first = false;
  });
}

// fn(std::integral_constant<int, N>) with N the number of joints if it is
// one the kernels are unrolled for (2, 3, 4), else 0; always 0 for a Jet.
template <typename T, typename Fn>
void with_joints(int n, Fn&& fn) {
  if constexpr (!std::is_same_v<T, double>) {
    fn(std::integral_constant<int, 0>{});
    return;
  }
  switch (n) {
    case 2: fn(std::integral_constant<int, 2>{}); break;
    case 3: fn(std::integral_constant<int, 3>{}); break;
    case 4: fn(std::integral_constant<int, 4>{}); break;
    default: fn(std::integral_constant<int, 0>{}); break;
  }
}

// Visits every (obstacle, link) pair of a posture (p: the end points of its
// `links` links) in the constraint order: fn(obstacle, its index, link,
// squared distance from the obstacle's centre to the link). The obstacle is
// a local copy the callers' sums cannot overwrite; the link count is a
// run-time int: with p.size() of a std::array GCC unrolls the loop and the
// paper fitness costs 904 instructions per sample instead of 899
// (callgrind, paper-obstacle).
template <typename P, typename Fn>
void for_each_link_obstacle(const std::vector<Circle>& obstacles, const P& p, int links, Fn&& fn) {
  using V = std::decay_t<decltype(p[0])>;
  using T = decltype(V::x);
  const Circle* circles = obstacles.data();
  const int count = static_cast<int>(obstacles.size());
  for (int o = 0; o < count; ++o) {
    const Circle ob = circles[o];
    V base{T(0.0), T(0.0)};
    for (int k = 0; k < links; ++k) {
      fn(ob, o, k, segment_distance2(base, p[k], ob.x, ob.y));
      base = p[k];
    }
  }
}

// The smooth form's rows of one instant, in the layout's order from `out`:
// each joint's torque (tau_i / ((1 - torque_margin) tau_i,max))^2 - 1, then
// each obstacle and link's clearance 1 - d^2 / (r + clearance_margin)^2. The
// one definition for a criteria sample and a point the exchange method adds.
template <typename T, typename Tau, typename P>
[[gnu::always_inline]] inline void instant_rows(const Scenario& s, int n, const Tau& tau,
                                                const P& p, T* out) {
  for (int i = 0; i < n; ++i) {
    const T r = tau[i] / ((1.0 - s.torque_margin) * s.robot.torque_limits[i]);
    out[i] = r * r - 1.0;
  }
  for_each_link_obstacle(s.obstacles, p, n, [&](const Circle& ob, int o, int k, const T& d2) {
    const double R = ob.radius + s.clearance_margin;
    out[n + o * n + k] = 1.0 - d2 / (R * R);
  });
}

// Continuous time. The verification's channels at any instant of a segment
// (local time t), in the smooth form's row order: each joint's
// |tau_i| / tau_i,max, then each obstacle and link's clearance (distance
// from the obstacle's centre to the link, less its radius).
inline void channels_at(const Scenario& s, const Trajectory<double>& traj, int n, int segment, double t,
                 std::vector<double>& out) {
  std::vector<double> q(n), qd(n), qdd(n), tau(n);
  std::vector<Vec2<double>> p(n);
  traj.evaluate<0>(segment, t, q.data(), qd.data(), qdd.data());
  detail::arm_state<0, true>(s.robot, q.data(), qd.data(), qdd.data(), p.data(), tau.data());
  out.assign(n + n * s.obstacles.size(), 0.0);
  for (int i = 0; i < n; ++i) out[i] = std::abs(tau[i]) / s.robot.torque_limits[i];
  for_each_link_obstacle(s.obstacles, p, n, [&](const Circle& ob, int o, int l, double d2) {
    out[n + o * n + l] = std::sqrt(d2) - ob.radius;
  });
}

// The largest value of g(t) on [a, b] by Brent's method (Boost.Math), the
// offset from a as the variable so that its precision, half a double's
// digits of b - a (a grid step or two: ~1e-11 s), is far below 1e-10 s.
inline std::pair<double, double> refined_max(const std::function<double(double)>& g, double a, double b) {
  const auto r = boost::math::tools::brent_find_minima(
      [&](double u) { return -g(a + u); }, 0.0, b - a, std::numeric_limits<double>::digits / 2);
  return {a + r.first, -r.second};
}

// Sampled local maxima within this of their kind's largest are refined: far
// more than a value can move between two dense samples (h^2/8 times its
// second derivative: ~1e-6 m and ~1e-5 of a limit at 2,000 samples per
// segment), so the refined extremes are the trajectory's true ones.
constexpr double kRefineTorqueMargin = 1e-3, kRefineClearanceMargin = 1e-4;
// The exchange method's instants lie on a lattice of this many steps per
// step of the dense grid: the refined worst instants of different runs (the
// hybrid shares their rows) then coincide when they are the same to ~1e-6
// of a segment, and a dip between the snapped and the true instant is of
// order (1/128 of a grid step)^2, ~1e-10 of what the grid misses.
constexpr int kInstantLattice = 64;

// A problem is made only of a scenario validate() passed: one that skipped it
// has no start configuration (Trajectory would read past an empty vector).
inline Scenario checked(Scenario s) {
  if (!s.validated)
    throw std::invalid_argument("TrajectoryProblem: scenario '" + s.name +
                                "' was not validated (call validate() after changing it)");
  return s;
}

}  // namespace armplan::sampling
