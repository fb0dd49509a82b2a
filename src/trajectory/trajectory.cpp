#include "armplan/trajectory/trajectory.hpp"

#include <ceres/jet.h>

#include "model/scalar.hpp"

namespace armplan {

template <typename T>
std::array<T, 5> quartic_coefficients(const T& p0, const T& v0, const T& acc0,
                                      const T& p1, const T& v1, const T& d) {
  const T d2 = d * d, d3 = d2 * d, d4 = d3 * d;
  return {p0, v0, acc0 / 2.0,
          (4.0 * p1 - 4.0 * p0 - 3.0 * v0 * d - v1 * d - acc0 * d2) / d3,
          (3.0 * p0 - 3.0 * p1 + 2.0 * v0 * d + v1 * d + acc0 * d2 / 2.0) / d4};
}

template <typename T>
std::array<T, 6> quintic_coefficients(const T& p0, const T& v0, const T& acc0,
                                      const T& p1, const T& v1, const T& acc1,
                                      const T& d) {
  const T D = p1 - p0;
  const T d2 = d * d, d3 = d2 * d, d4 = d3 * d, d5 = d4 * d;
  return {p0,
          v0,
          acc0 / 2.0,
          (20.0 * D - (8.0 * v1 + 12.0 * v0) * d - (3.0 * acc0 - acc1) * d2) / (2.0 * d3),
          (-30.0 * D + (14.0 * v1 + 16.0 * v0) * d + (3.0 * acc0 - 2.0 * acc1) * d2) /
              (2.0 * d4),
          // formulation.md prints -(acc1 - acc0) T^2 here; the boundary
          // conditions need -(acc0 - acc1) T^2 (as in Craig's textbook form).
          (12.0 * D - 6.0 * (v1 + v0) * d - (acc0 - acc1) * d2) / (2.0 * d5)};
}

template <typename T>
Trajectory<T>::Trajectory(int joints, int via_points, const T* q_start, const T* q_via,
                          const T* qd_via, const T* q_final, const T* durations)
    : joints_(joints), durations_(durations, durations + via_points + 1) {
  coeffs_.resize(static_cast<size_t>(segments()) * joints_);
  for (int j = 0; j < joints_; ++j) {
    T p = q_start[j], v(0.0), acc(0.0);
    for (int s = 0; s < via_points; ++s) {
      const T& p1 = q_via[s * joints_ + j];
      const T& v1 = qd_via[s * joints_ + j];
      const T& d = durations_[s];
      const auto a = quartic_coefficients(p, v, acc, p1, v1, d);
      coeffs_[s * joints_ + j] = {a[0], a[1], a[2], a[3], a[4], T(0.0)};
      // acceleration at the via point, carried into the next segment (eq. 12)
      acc = 2.0 * a[2] + 6.0 * a[3] * d + 12.0 * a[4] * d * d;
      p = p1;
      v = v1;
    }
    coeffs_[via_points * joints_ + j] = quintic_coefficients(
        p, v, acc, q_final[j], T(0.0), T(0.0), durations_[via_points]);
  }
  derivs_.resize(coeffs_.size());
  for (size_t i = 0; i < coeffs_.size(); ++i) {
    const std::array<T, 6>& c = coeffs_[i];
    derivs_[i] = {2.0 * c[2], 3.0 * c[3], 4.0 * c[4], 6.0 * c[3], 12.0 * c[4]};
  }
}

template <typename T>
T Trajectory<T>::total_duration() const {
  T sum(0.0);
  for (const T& d : durations_) sum += d;
  return sum;
}

template <typename T>
[[gnu::flatten]] void Trajectory<T>::evaluate_jet(int segment, const T& t, T* q, T* qd, T* qdd) const {
  evaluate_inline<0>(segment, t, q, qd, qdd);
}

template <typename T>
void Trajectory<T>::evaluate_at(const T& t, T* q, T* qd, T* qdd) const {
  T local = t;
  if (value_of(local) < 0.0) local = T(0.0);
  int s = 0;
  while (s + 1 < segments() && value_of(local) > value_of(durations_[s])) {
    local -= durations_[s];
    ++s;
  }
  if (value_of(local) > value_of(durations_[s])) local = durations_[s];
  evaluate(s, local, q, qd, qdd);
}

#define ARMPLAN_INSTANTIATE(T)                                                          \
  template std::array<T, 5> quartic_coefficients<T>(const T&, const T&, const T&,       \
                                                    const T&, const T&, const T&);      \
  template std::array<T, 6> quintic_coefficients<T>(const T&, const T&, const T&,       \
                                                    const T&, const T&, const T&,       \
                                                    const T&);                          \
  template class Trajectory<T>;
ARMPLAN_INSTANTIATE(double)
ARMPLAN_INSTANTIATE(Jet)
#undef ARMPLAN_INSTANTIATE

}  // namespace armplan
