// The per-sample kernel of the arm, inline: one sine/cosine pair per joint
// gives the joint end points and (optionally) the inverse dynamics by
// recursive Newton-Euler. N is the number of joints when known at compile
// time (the sampling loops of trajectory_problem.cpp are instantiated for
// 2, 3 and 4 joints, so the loops unroll and the state stays in registers),
// 0 for any number. Internal to model/ and trajectory/ (robot.cpp and
// trajectory_problem.cpp include it); the public entry points are
// forward_kinematics, inverse_dynamics and kinematics_dynamics (robot.hpp).
#pragma once

#include <ceres/jet.h>

#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include "armplan/model/robot.hpp"
#include "model/scalar.hpp"

namespace armplan::detail {

// n values of T: a std::array when N is known, else a std::vector.
template <typename T, int N>
using Values = std::conditional_t<N == 0, std::vector<T>, std::array<T, N>>;

template <typename T, int N>
void size_to(Values<T, N>& v, int n) {
  if constexpr (N == 0) v.resize(static_cast<size_t>(n));
}

// Scratch room for n values: a std::array when N is known; else 16 on the
// stack and the heap only beyond (an arm of more than 16 links), so that no
// sample of any arm allocates.
template <typename V, int N>
struct Scratch {
  explicit Scratch(int) {}
  std::array<V, N> a;
  V& operator[](int k) { return a[static_cast<size_t>(k)]; }
  V* data() { return a.data(); }
};
template <typename V>
struct Scratch<V, 0> {
  explicit Scratch(int n) : p(stack) {
    if (n > 16) {
      heap.resize(static_cast<size_t>(n));
      p = heap.data();
    }
  }
  V stack[16];
  std::vector<V> heap;
  V* p;
  V& operator[](int k) { return p[k]; }
  V* data() { return p; }
};

// sin and cos of one angle: one call to the C library for double (glibc's
// sincos gives sin's and cos' bits), one pair of values shared by both
// derivatives for a Jet.
inline void sin_cos(double a, double* s, double* c) { ::sincos(a, s, c); }
inline void sin_cos(const Jet& a, Jet* s, Jet* c) {
  double sa, ca;
  ::sincos(a.a, &sa, &ca);
  *s = Jet(sa, ca * a.v);
  *c = Jet(ca, -sa * a.v);
}

// Any other scalar type (a SIMD batch: src/trajectory/simd_fitness_impl.hpp): its
// own sincos, found by argument-dependent lookup (xsimd::sincos).
template <typename T>
inline void sin_cos(const T& a, T* s, T* c) {
  const auto sc = sincos(a);
  *s = sc.first;
  *c = sc.second;
}

// The arm's constants as arm_state_from_angles reads them: pointers into a
// Robot, or into local copies a caller keeps (then the compiler knows that
// the outputs cannot overwrite them and keeps them in registers). An
// aggregate, no function: an inline function here would be compiled into the
// SIMD files with their AVX flags too, and the linker keeps one copy for all
// (tests/simd_symbols.sh).
struct ArmConstants {
  int n;
  const double* lengths;
  const double* masses;
  double gravity;
};

// The arm's state from the sines and cosines of its absolute link angles
// (sn, cs: n each, phi_k = q_1 + ... + q_k): p, the joint end points (n);
// tau (n) only when `dynamics`, then qd and qdd are read. Gravity acts along
// -y, folded in as an upward acceleration of the base (a_0 = g e_y). No call
// in it: the loops unroll and the state stays in registers.
template <int N, bool dynamics, typename T>
inline void arm_state_from_angles(const ArmConstants& arm, const T* sn, const T* cs, const T* qd,
                                  const T* qdd, Vec2<T>* p, T* tau) {
  const int n = N > 0 ? N : arm.n;
  const double* lengths = arm.lengths;
  const double* masses = arm.masses;
  // Link vectors r_k and tip accelerations a_k for the backward pass; not
  // zero-filled (Vec2 has no default member initializers).
  Scratch<Vec2<T>, N> r(n), acc(dynamics ? n : 0);
  [[maybe_unused]] T w, alpha;
  [[maybe_unused]] Vec2<T> a{T(0.0), T(arm.gravity)};
  if constexpr (dynamics) {
    w = qd[0];
    alpha = qdd[0];
  }
  for (int k = 0; k < n; ++k) {
    if constexpr (dynamics) {
      if (k > 0) {
        w += qd[k];
        alpha += qdd[k];
      }
    }
    const T& s = sn[k];
    const T& c = cs[k];
    r[k] = {lengths[k] * c, lengths[k] * s};
    if (k == 0)
      p[0] = r[0];
    else
      p[k] = {p[k - 1].x + r[k].x, p[k - 1].y + r[k].y};
    if constexpr (dynamics) {
      // a_k = a_{k-1} + alpha x r_k + w x (w x r_k)  (planar: alpha*(-ry, rx) - w^2 r)
      a.x += -alpha * r[k].y - w * w * r[k].x;
      a.y += alpha * r[k].x - w * w * r[k].y;
      acc[k] = a;
    }
  }
  if constexpr (dynamics) {
    // Backward pass: F_k = sum_{j>=k} m_j a_j, tau_k = tau_{k+1} + r_k x F_k.
    Vec2<T> f{masses[n - 1] * acc[n - 1].x, masses[n - 1] * acc[n - 1].y};
    T t = r[n - 1].x * f.y - r[n - 1].y * f.x;
    tau[n - 1] = t;
    for (int k = n - 2; k >= 0; --k) {
      f.x += masses[k] * acc[k].x;
      f.y += masses[k] * acc[k].y;
      t += r[k].x * f.y - r[k].y * f.x;
      tau[k] = t;
    }
  }
}

// The sines and cosines of the absolute link angles of the joint angles q
// (n): sn[k * stride], cs[k * stride] for link k.
template <int N, typename T>
inline void link_sin_cos(int n, const T* q, T* sn, T* cs, int stride = 1) {
  T phi = q[0];
  for (int k = 0; k < (N > 0 ? N : n); ++k) {
    if (k > 0) phi += q[k];
    sin_cos(phi, &sn[k * stride], &cs[k * stride]);
  }
}

// Both: the arm's state at joint angles q (n), see arm_state_from_angles.
template <int N, bool dynamics, typename T>
inline void arm_state(const Robot& robot, const T* q, const T* qd, const T* qdd, Vec2<T>* p,
                      T* tau) {
  const int n = N > 0 ? N : robot.dof();
  Scratch<T, N> sn(n), cs(n);
  link_sin_cos<N>(n, q, sn.data(), cs.data());
  const ArmConstants arm{n, robot.lengths.data(), robot.masses.data(), robot.gravity};
  arm_state_from_angles<N, dynamics>(arm, sn.data(), cs.data(), qd, qdd, p, tau);
}

}  // namespace armplan::detail
