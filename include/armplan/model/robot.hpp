// Planar serial arm with revolute joints in the vertical plane (y up, gravity
// along -y), point masses at the link tips (formulation.md, "Robot").
// Kinematics and dynamics are templates on the scalar type, instantiated for
// double and armplan::Jet in robot.cpp.
#pragma once

#include <string>
#include <vector>

namespace armplan {

struct Robot {
  std::vector<double> lengths;        // l_k > 0 [m]
  std::vector<double> masses;         // m_k > 0 [kg], at the tip of link k
  std::vector<double> torque_limits;  // tau_k,max > 0 [Nm]
  double gravity = 9.81;              // [m/s^2], acts along -y

  int dof() const { return static_cast<int>(lengths.size()); }
  double reach() const;  // sum of the link lengths
};

// A point or vector in the plane. No default member initializers, so that a
// scratch array of them costs no zero-fill; `Vec2<double> v{}` is zero.
template <typename T>
struct Vec2 {
  T x, y;
};

// Sign of the elbow angle chosen by inverse kinematics: for the 3R arm the
// elbow is joint 2 (q2 > 0 is `positive`), for the 2R arm joint 2 as well.
enum class Elbow { positive, negative };
const char* to_string(Elbow e);

// Joint end points p_1..p_n (the base p_0 = 0 is not stored); p[n-1] is the
// end effector. `p` has room for n entries.
template <typename T>
void forward_kinematics(const Robot& robot, const T* q, Vec2<T>* p);

// Squared distance from point c to the segment [a, b]; C1 in its arguments
// (T: double or a Jet, whose comparisons look at the value).
template <typename T>
T segment_distance2(const Vec2<T>& a, const Vec2<T>& b, double cx, double cy) {
  const T dx = b.x - a.x, dy = b.y - a.y;
  const T len2 = dx * dx + dy * dy;
  T u = ((cx - a.x) * dx + (cy - a.y) * dy) / len2;
  if (u < 0.0) u = T(0.0);
  if (u > 1.0) u = T(1.0);
  const T px = a.x + u * dx - cx, py = a.y + u * dy - cy;
  return px * px + py * py;
}

// The state of the arm at one instant from one sine/cosine pair per joint:
// the joint end points p (n entries) and, when tau is not null, the inverse
// dynamics as inverse_dynamics computes it (same operations, same bits).
// The sampling kernel of the criteria and the smooth form calls this.
template <typename T>
void kinematics_dynamics(const Robot& robot, const T* q, const T* qd, const T* qdd,
                         Vec2<T>* p, T* tau);

// Inverse dynamics by recursive Newton-Euler for point masses at the tips:
// tau = M(q) qdd + C(q, qd) qd + G(q). Cost O(n).
template <typename T>
void inverse_dynamics(const Robot& robot, const T* q, const T* qd, const T* qdd,
                      T* tau);

// 2R inverse kinematics of the point (x, y) for links l1, l2 with the given
// elbow sign: absolute angle of link 1 (a1) and relative elbow angle (q2).
// Returns the cosine of the elbow angle before clamping; the pose is
// reachable iff |cos| <= 1. When it is not, the angles are computed from the
// cosine clamped into [-1, 1] (a continuous extension used by the smooth form).
template <typename T>
T inverse_kinematics_2r(double l1, double l2, const T& x, const T& y, Elbow elbow,
                        T* a1, T* q2);

// Final/initial posture of an n-joint arm whose end effector sits at (x, y).
// n = 2: plain 2R IK, `redundancy` unused. n >= 3: redundancy holds n-2
// values, the relative angles q_1..q_{n-3} followed by the end-effector
// orientation phi_n = q_1 + ... + q_n; the last three joints are solved by 3R
// IK through the wrist point. Every joint angle is wrapped into (-pi, pi].
// Returns the elbow cosine as inverse_kinematics_2r does.
template <typename T>
T posture_from_task(const Robot& robot, const T& x, const T& y, const T* redundancy,
                    Elbow elbow, T* q);

// Number of redundancy parameters of a task that fixes the end-effector
// position only (m = 2): n - 2.
inline int redundancy_count(int dof) { return dof - 2; }

// Wraps an angle into (-pi, pi] (the derivative passes through unchanged).
template <typename T>
T wrap_angle(const T& a);

}  // namespace armplan
