// The SIMD fitness kernel (src/trajectory/simd_fitness.hpp), templated on xsimd's
// arch; included only by the per-arch translation units (simd_avx2.cpp,
// simd_avx512.cpp), which are compiled with that arch's flags.
//
// Each of them first defines ARMPLAN_SIMD_TU (the namespace of its kernel)
// and renames the namespace xsimd (header-only) to one of its own: an
// inline function that two files compiled with different flags both emit
// is one symbol to the linker, which keeps one copy for every caller (the
// AVX-512 file's xsimd helpers, __kernel_rem_pio2, could otherwise run on an
// AVX2-only CPU). What the kernels share with the rest of armplan is
// out of line in baseline files (posture_from_task, the coefficient
// templates) or inlined.
#pragma once

#ifndef ARMPLAN_SIMD_TU
#error "define ARMPLAN_SIMD_TU (and rename xsimd) before including simd_fitness_impl.hpp"
#endif

#include <xsimd/xsimd.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "model/arm_kernel.hpp"
#include "trajectory/simd_fitness.hpp"
#include "armplan/trajectory/trajectory.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

namespace armplan::simd::ARMPLAN_SIMD_TU::detail {

// One lane's decoded chromosome, in double, as TrajectoryProblem::criteria
// decodes it: coefficients by the same templates (the same bits).
struct LaneData {
  bool reachable = false;
  double elbow_cosine = 0;
  std::vector<double> durations;             // segments
  std::vector<std::array<double, 6>> coeffs;  // [segment][joint]
};

inline void decode_lane(const TrajectoryProblem& p, const double* x, LaneData& d) {
  const Scenario& s = p.scenario();
  const Layout& L = p.layout();
  const int n = L.joints, mp = L.via_points;
  thread_local std::vector<double> q_final;
  q_final.resize(static_cast<size_t>(n));
  d.elbow_cosine = posture_from_task(s.robot, s.goal_x, s.goal_y, x + L.redundancy(), s.goal_elbow,
                                     q_final.data());
  d.reachable = std::abs(d.elbow_cosine) <= 1.0;
  d.durations.assign(x + L.times(), x + L.times() + mp + 1);
  d.coeffs.resize(static_cast<size_t>(mp + 1) * n);
  const double* q_via = x + L.angles();
  const double* qd_via = x + L.velocities();
  for (int j = 0; j < n; ++j) {  // Trajectory's constructor, in double
    double pos = s.start_joints[j], v = 0.0, acc = 0.0;
    for (int k = 0; k < mp; ++k) {
      const double p1 = q_via[k * n + j], v1 = qd_via[k * n + j], dur = d.durations[k];
      const auto a = quartic_coefficients(pos, v, acc, p1, v1, dur);
      d.coeffs[k * n + j] = {a[0], a[1], a[2], a[3], a[4], 0.0};
      acc = 2.0 * a[2] + 6.0 * a[3] * dur + 12.0 * a[4] * dur * dur;
      pos = p1;
      v = v1;
    }
    d.coeffs[mp * n + j] = quintic_coefficients(pos, v, acc, d.reachable ? q_final[j] : pos, 0.0,
                                                0.0, d.durations[mp]);
  }
}

template <class B>
B batch_distance2(const Vec2<B>& a, const Vec2<B>& b, double cx, double cy) {
  const B dx = b.x - a.x, dy = b.y - a.y;
  const B len2 = dx * dx + dy * dy;
  B u = ((cx - a.x) * dx + (cy - a.y) * dy) / len2;
  u = xsimd::select(u < 0.0, B(0.0), u);  // as the scalar ifs (NaN kept)
  u = xsimd::select(u > 1.0, B(1.0), u);
  const B px = a.x + u * dx - cx, py = a.y + u * dy - cy;
  return px * px + py * py;
}

// The criteria kernel for N joints (0: any), lanes of B.
template <int N, class B>
void kernel(const TrajectoryProblem& p, const std::vector<LaneData>& lanes, int count, Score* out) {
  using armplan::detail::Scratch;
  const Scenario& s = p.scenario();
  const int n = N > 0 ? N : p.layout().joints;
  const int segments = p.layout().via_points + 1;
  const int per_segment = s.samples_per_segment;
  constexpr int W = static_cast<int>(B::size);
  auto lane = [&](int l) -> const LaneData& { return lanes[static_cast<size_t>(l < count ? l : 0)]; };
  // Coefficients and derivative products by segment and joint, lanes packed.
  thread_local std::vector<std::array<B, 6>> coeffs;
  thread_local std::vector<std::array<B, 5>> derivs;
  thread_local std::vector<B> durations;
  coeffs.resize(static_cast<size_t>(segments) * n);
  derivs.resize(coeffs.size());
  durations.resize(static_cast<size_t>(segments));
  alignas(64) double v[W];
  for (int sg = 0; sg < segments; ++sg) {
    for (int l = 0; l < W; ++l) v[l] = lane(l).durations[static_cast<size_t>(sg)];
    durations[static_cast<size_t>(sg)] = B::load_aligned(v);
  }
  for (size_t i = 0; i < coeffs.size(); ++i) {
    for (int c = 0; c < 6; ++c) {
      for (int l = 0; l < W; ++l) v[l] = lane(l).coeffs[i][static_cast<size_t>(c)];
      coeffs[i][static_cast<size_t>(c)] = B::load_aligned(v);
    }
    const std::array<B, 6>& c = coeffs[i];
    derivs[i] = {2.0 * c[2], 3.0 * c[3], 4.0 * c[4], 6.0 * c[3], 12.0 * c[4]};
  }

  Scratch<B, N> q(n), qd(n), qdd(n), tau(n), q_prev(n);
  Scratch<Vec2<B>, N> pts(n);
  B f_ot(0.0), f_q(0.0), f_c(0.0), penetration(0.0);
  B worst_over(-std::numeric_limits<double>::infinity());
  auto collision = B(1.0) != B(1.0);  // all false
  Vec2<B> tip_prev{B(0.0), B(0.0)};
  bool first = true;
  const double* limits = s.robot.torque_limits.data();
  for (int sg = 0; sg < segments; ++sg) {
    const B& d = durations[static_cast<size_t>(sg)];
    const std::array<B, 6>* cs = &coeffs[static_cast<size_t>(sg) * n];
    const std::array<B, 5>* ds = &derivs[static_cast<size_t>(sg) * n];
    const bool last = sg + 1 == segments;
    for (int k = (sg == 0 ? 0 : 1); k < per_segment; ++k) {
      const B t = d * (static_cast<double>(k) / (per_segment - 1));
      // Trajectory's own polynomial evaluation, on batches.
      for (int j = 0; j < n; ++j) {
        if (last)
          Trajectory<double>::joint_polynomial<true>(cs[j], ds[j], t, &q[j], &qd[j], &qdd[j]);
        else
          Trajectory<double>::joint_polynomial<false>(cs[j], ds[j], t, &q[j], &qd[j], &qdd[j]);
      }
      armplan::detail::arm_state<N, true>(s.robot, q.data(), qd.data(), qdd.data(), pts.data(),
                                          tau.data());
      // TrajectoryProblem::criteria's reductions.
      for (int j = 0; j < n; ++j) {
        const double limit = limits[j];
        const B excess = xsimd::abs(tau[j]) - limit;
        f_ot += xsimd::select(excess > 0.0, excess, B(0.0));  // std::max(0.0, excess)
        const B over = excess - s.torque_tolerance * limit;
        worst_over = xsimd::select(worst_over < over, over, worst_over);
      }
      const Vec2<B>& tip = pts[n - 1];
      if (!first) {
        for (int j = 0; j < n; ++j) f_q += xsimd::abs(q[j] - q_prev[j]);
        const B dx = tip.x - tip_prev.x, dy = tip.y - tip_prev.y;
        f_c += xsimd::sqrt(dx * dx + dy * dy);
      }
      for (const Circle& o : s.obstacles) {
        Vec2<B> base{B(0.0), B(0.0)};
        const double r = o.radius;
        for (int j = 0; j < n; ++j) {
          const B d2 = batch_distance2(base, pts[j], o.x, o.y);
          const auto hit = d2 < r * r;
          collision = collision | hit;
          penetration += xsimd::select(hit, r - xsimd::sqrt(d2), B(0.0));
          base = pts[j];
        }
      }
      tip_prev = tip;
      for (int j = 0; j < n; ++j) q_prev[j] = q[j];
      first = false;
    }
  }
  alignas(64) double fot[W], fq[W], fc[W], over[W];
  f_ot.store_aligned(fot);
  f_q.store_aligned(fq);
  f_c.store_aligned(fc);
  worst_over.store_aligned(over);
  alignas(64) double hit[W];
  xsimd::select(collision, B(1.0), B(0.0)).store_aligned(hit);
  const double* w = s.weights;
  for (int l = 0; l < count; ++l) {
    const LaneData& ld = lanes[static_cast<size_t>(l)];
    if (!ld.reachable) {
      out[l] = Score{std::numeric_limits<double>::infinity(), false};
      continue;
    }
    double t_T = 0;
    for (double dur : ld.durations) t_T += dur;
    const double f_f = w[0] * fot[l] + w[1] * fq[l] + w[2] * fc[l] + w[3] * t_T;
    const double fitness = hit[l] != 0.0 ? std::numeric_limits<double>::infinity() : f_f;
    out[l] = Score{fitness, std::isfinite(fitness) && !(over[l] > 0)};
  }
}

template <class Arch>
void scores(const TrajectoryProblem& p, const double* const* xs, int count, Score* out) {
  using B = xsimd::batch<double, Arch>;
  thread_local std::vector<LaneData> lanes;
  lanes.resize(B::size);
  for (int l = 0; l < count; ++l) decode_lane(p, xs[l], lanes[static_cast<size_t>(l)]);
  switch (p.layout().joints) {
    case 2: kernel<2, B>(p, lanes, count, out); break;
    case 3: kernel<3, B>(p, lanes, count, out); break;
    case 4: kernel<4, B>(p, lanes, count, out); break;
    default: kernel<0, B>(p, lanes, count, out); break;
  }
}

}  // namespace armplan::simd::ARMPLAN_SIMD_TU::detail
