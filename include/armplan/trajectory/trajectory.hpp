// Joint-space trajectory through via points (formulation.md, "Trajectory in
// joint space"): quartics from the start through the m_p via points, then one
// quintic to the final point; m_p = 0 gives a single quintic. Velocity and
// acceleration are zero at the start and final points; acceleration is
// continuous at every via point.
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace armplan {

// a0..a4 of a quartic with position p0, velocity v0 and acceleration acc0 at
// t = 0 and position p1, velocity v1 at t = T.
template <typename T>
std::array<T, 5> quartic_coefficients(const T& p0, const T& v0, const T& acc0,
                                      const T& p1, const T& v1, const T& duration);

// b0..b5 of a quintic with position, velocity and acceleration given at both ends.
template <typename T>
std::array<T, 6> quintic_coefficients(const T& p0, const T& v0, const T& acc0,
                                      const T& p1, const T& v1, const T& acc1,
                                      const T& duration);

template <typename T>
class Trajectory {
 public:
  // q_start, q_final: n values; q_via, qd_via: m_p * n values (via point
  // major); durations: m_p + 1 values, all > 0.
  Trajectory(int joints, int via_points, const T* q_start, const T* q_via,
             const T* qd_via, const T* q_final, const T* durations);

  int joints() const { return joints_; }
  int segments() const { return static_cast<int>(durations_.size()); }
  const T& duration(int segment) const { return durations_[segment]; }
  T total_duration() const;

  // Position, velocity, acceleration of every joint at local time t of a
  // segment (any of the outputs may be null). Inline, as the innermost call
  // of every evaluation; a quartic segment is evaluated as a quartic (its c5
  // is zero: the same values as the quintic form, bit for bit).
  // N: the number of joints if known at compile time (0: any).
  // For a Jet it is out of line (evaluate_jet, trajectory.cpp, flattened):
  // inlined into the big sampling loops of the smooth form, GCC left Eigen's
  // Jet operations as calls (3x slower).
  template <int N = 0>
  void evaluate(int segment, const T& t, T* q, T* qd, T* qdd) const {
    if constexpr (!std::is_same_v<T, double>) {
      evaluate_jet(segment, t, q, qd, qdd);
    } else {
      evaluate_inline<N>(segment, t, q, qd, qdd);
    }
  }
  void evaluate_jet(int segment, const T& t, T* q, T* qd, T* qdd) const;
  template <int N = 0>
  void evaluate_inline(int segment, const T& t, T* q, T* qd, T* qdd) const {
    const int n = N > 0 ? N : joints_;
    const std::array<T, 6>* cs = &coeffs_[static_cast<std::size_t>(segment) * n];
    const std::array<T, 5>* ds = &derivs_[static_cast<std::size_t>(segment) * n];
    if (segment + 1 == segments()) {
      for (int j = 0; j < n; ++j)
        joint_polynomial<true>(cs[j], ds[j], t, q ? q + j : nullptr, qd ? qd + j : nullptr,
                               qdd ? qdd + j : nullptr);
      return;
    }
    for (int j = 0; j < n; ++j)
      joint_polynomial<false>(cs[j], ds[j], t, q ? q + j : nullptr, qd ? qd + j : nullptr,
                              qdd ? qdd + j : nullptr);
  }

  // The one joint's polynomial at local time t: position, velocity and
  // acceleration (each output may be null) from its coefficients c and
  // derivative products d (derivatives()); a quartic (quintic = false) is
  // evaluated as a quartic (its c5 is zero: the same values as the quintic
  // form, bit for bit). The one definition of the evaluation for every scalar
  // type (a SIMD batch of lanes too: src/trajectory/simd_fitness_impl.hpp).
  template <bool quintic, typename C, typename D, typename S>
  static void joint_polynomial(const C& c, const D& d, const S& t, S* q, S* qd, S* qdd) {
    if constexpr (quintic) {
      if (q) *q = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
      if (qd) *qd = c[1] + t * (d[0] + t * (d[1] + t * (d[2] + t * 5.0 * c[5])));
      if (qdd) *qdd = d[0] + t * (d[3] + t * (d[4] + t * 20.0 * c[5]));
    } else {
      if (q) *q = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * c[4])));
      if (qd) *qd = c[1] + t * (d[0] + t * (d[1] + t * d[2]));
      if (qdd) *qdd = d[0] + t * (d[3] + t * d[4]);
    }
  }

  // The derivative products of joint j on a segment (see derivs_).
  const std::array<T, 5>& derivatives(int segment, int joint) const {
    return derivs_[static_cast<std::size_t>(segment * joints_ + joint)];
  }

  // The same at global time t in [0, total_duration()] (clamped).
  void evaluate_at(const T& t, T* q, T* qd, T* qdd) const;

  // Coefficients c0..c5 of joint j on a segment (a quartic has c5 = 0).
  const std::array<T, 6>& coefficients(int segment, int joint) const {
    return coeffs_[segment * joints_ + joint];
  }

 private:
  int joints_;
  std::vector<T> durations_;
  std::vector<std::array<T, 6>> coeffs_;  // [segment][joint]
  // The products evaluate() needs: 2 c2, 3 c3, 4 c4 (velocity), 6 c3, 12 c4
  // (acceleration); the same products as written out, so the same bits.
  std::vector<std::array<T, 5>> derivs_;  // [segment][joint]
};

}  // namespace armplan
