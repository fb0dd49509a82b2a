#include "armplan/trajectory/trajectory_problem.hpp"

#include <boost/math/tools/minima.hpp>
#include <ceres/jet.h>

#include <algorithm>
#include <iterator>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <tuple>
#include <type_traits>

#include "model/arm_kernel.hpp"
#include "trajectory/simd_fitness.hpp"
#include "trajectory/smooth_tangents.hpp"
#include "model/scalar.hpp"

namespace armplan {
namespace {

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
void channels_at(const Scenario& s, const Trajectory<double>& traj, int n, int segment, double t,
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
std::pair<double, double> refined_max(const std::function<double(double)>& g, double a, double b) {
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
Scenario checked(Scenario s) {
  if (!s.validated)
    throw std::invalid_argument("TrajectoryProblem: scenario '" + s.name +
                                "' was not validated (call validate() after changing it)");
  return s;
}
}  // namespace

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

std::vector<Problem::Pin> TrajectoryProblem::collapsed_start() const {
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

std::vector<double> TrajectoryProblem::time_scaled(const double* x, double alpha) const {
  std::vector<double> y(x, x + dimension());
  for (int i = layout_.velocities(); i < layout_.times(); ++i) y[i] /= alpha;
  for (int i = layout_.times(); i < dimension(); ++i) y[i] *= alpha;
  for (int i = 0; i < dimension(); ++i)
    if (!(y[i] >= lower_[i] && y[i] <= upper_[i])) return {};
  return y;
}

Problem::Retimed TrajectoryProblem::within_limits(const double* x, double max_alpha) const {
  const Verification v = verify(x);
  if (!v.reachable || !(v.min_clearance >= scenario_.clearance_tolerance - kContinuousClearanceSlack))
    return {};
  if (v.peak_torque_ratio <= 1.0) return {std::vector<double>(x, x + dimension()), 1.0};
  // The smallest slowing that keeps the limits: over beta = 1 / alpha^2 each
  // sample's |g + beta d| / tau_max is convex (g: gravity, d: the dynamic
  // part), so the peak is too and the betas that keep it at most 1 are an
  // interval; from alpha = 1 (outside it) steps growing fourfold find a
  // point in it, and bisection the end next to 1.
  auto keeps = [&](const std::vector<double>& y) {
    const Verification w = verify(y.data());
    return w.peak_torque_ratio <= 1.0 && w.feasible;
  };
  double lo = 1.0, hi = 0;
  Retimed out;
  for (double step = 1e-7; lo < max_alpha; step *= 4) {
    const double alpha = std::min(1.0 + step, max_alpha);
    std::vector<double> y = time_scaled(x, alpha);
    if (y.empty()) return {};
    if (keeps(y)) {
      hi = alpha;
      out = {std::move(y), hi};
      break;
    }
    lo = alpha;
  }
  if (out.x.empty()) return {};
  while (hi - lo > 1e-9 * hi) {
    const double mid = 0.5 * (lo + hi);
    std::vector<double> y = time_scaled(x, mid);
    if (!y.empty() && keeps(y)) {
      hi = mid;
      out = {std::move(y), mid};
    } else {
      lo = mid;
    }
  }
  return out;
}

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
