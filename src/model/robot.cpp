#include "armplan/model/robot.hpp"

#include <ceres/jet.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <type_traits>

#include "model/arm_kernel.hpp"
#include "model/scalar.hpp"

namespace armplan {

double Robot::reach() const {
  return std::accumulate(lengths.begin(), lengths.end(), 0.0);
}

const char* to_string(Elbow e) { return e == Elbow::positive ? "positive" : "negative"; }

template <typename T>
T wrap_angle(const T& a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double v = value_of(a);
  // k such that v - k 2pi lies in (-pi, pi]
  const double k = std::ceil((v - std::numbers::pi) / kTwoPi);
  return a - T(k * kTwoPi);
}

// Unrolled for 2, 3 and 4 joints as the sampling loops are (a Jet pass
// comes here out of line: trajectory_problem.cpp), flattened so that every
// Jet operation is inlined.
template <typename T>
[[gnu::flatten]] void kinematics_dynamics(const Robot& robot, const T* q, const T* qd,
                                          const T* qdd, Vec2<T>* p, T* tau) {
  auto run = [&](auto N) {
    if (tau)
      detail::arm_state<N.value, true>(robot, q, qd, qdd, p, tau);
    else
      detail::arm_state<N.value, false>(robot, q, qd, qdd, p, tau);
  };
  switch (robot.dof()) {
    case 2: run(std::integral_constant<int, 2>{}); break;
    case 3: run(std::integral_constant<int, 3>{}); break;
    case 4: run(std::integral_constant<int, 4>{}); break;
    default: run(std::integral_constant<int, 0>{}); break;
  }
}

template <typename T>
void forward_kinematics(const Robot& robot, const T* q, Vec2<T>* p) {
  kinematics_dynamics<T>(robot, q, nullptr, nullptr, p, nullptr);
}

template <typename T>
void inverse_dynamics(const Robot& robot, const T* q, const T* qd, const T* qdd,
                      T* tau) {
  detail::Scratch<Vec2<T>, 0> p(robot.dof());
  kinematics_dynamics(robot, q, qd, qdd, p.data(), tau);
}

template <typename T>
T inverse_kinematics_2r(double l1, double l2, const T& x, const T& y, Elbow elbow,
                        T* a1, T* q2) {
  using std::acos;
  using std::atan2;
  using std::cos;
  using std::sin;
  const T c2 = (x * x + y * y - T(l1 * l1 + l2 * l2)) / T(2.0 * l1 * l2);
  // Clamp strictly inside [-1, 1]: acos' derivative is infinite at the ends.
  constexpr double kEdge = 1.0 - 1e-12;
  T cc = c2;
  if (value_of(cc) > kEdge) cc = T(kEdge);
  if (value_of(cc) < -kEdge) cc = T(-kEdge);
  T e = acos(cc);
  if (elbow == Elbow::negative) e = -e;
  *q2 = e;
  *a1 = atan2(y, x) - atan2(T(l2) * sin(e), T(l1) + T(l2) * cos(e));
  return c2;
}

template <typename T>
T posture_from_task(const Robot& robot, const T& x, const T& y, const T* redundancy,
                    Elbow elbow, T* q) {
  using std::cos;
  using std::sin;
  const int n = robot.dof();
  if (n == 2) {
    T a1, e;
    const T c = inverse_kinematics_2r(robot.lengths[0], robot.lengths[1], x, y, elbow,
                                      &a1, &e);
    q[0] = wrap_angle(a1);
    q[1] = wrap_angle(e);
    return c;
  }
  // Free proximal joints, then 3R IK of the last three links.
  T phi(0.0), bx(0.0), by(0.0);
  for (int k = 0; k < n - 3; ++k) {
    q[k] = redundancy[k];
    phi += q[k];
    bx += robot.lengths[k] * cos(phi);
    by += robot.lengths[k] * sin(phi);
  }
  const T& orient = redundancy[n - 3];
  const double l3 = robot.lengths[n - 1];
  const T wx = x - l3 * cos(orient) - bx;
  const T wy = y - l3 * sin(orient) - by;
  T a1, e;
  const T c = inverse_kinematics_2r(robot.lengths[n - 3], robot.lengths[n - 2], wx, wy,
                                    elbow, &a1, &e);
  q[n - 3] = a1 - phi;
  q[n - 2] = e;
  q[n - 1] = orient - a1 - e;
  for (int k = 0; k < n; ++k) q[k] = wrap_angle(q[k]);
  return c;
}

#define ARMPLAN_INSTANTIATE(T)                                                        \
  template T wrap_angle<T>(const T&);                                                 \
  template void kinematics_dynamics<T>(const Robot&, const T*, const T*, const T*,    \
                                       Vec2<T>*, T*);                                 \
  template void forward_kinematics<T>(const Robot&, const T*, Vec2<T>*);              \
  template void inverse_dynamics<T>(const Robot&, const T*, const T*, const T*, T*);  \
  template T inverse_kinematics_2r<T>(double, double, const T&, const T&, Elbow, T*,  \
                                      T*);                                            \
  template T posture_from_task<T>(const Robot&, const T&, const T&, const T*, Elbow,  \
                                  T*);
ARMPLAN_INSTANTIATE(double)
ARMPLAN_INSTANTIATE(Jet)
#undef ARMPLAN_INSTANTIATE

}  // namespace armplan
