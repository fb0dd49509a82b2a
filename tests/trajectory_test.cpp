// Quartic and quintic segments against their boundary conditions and against
// an independent solve of the same linear system.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "armplan/trajectory/trajectory.hpp"

using namespace armplan;

namespace {
double poly(const std::array<double, 6>& c, double t, int derivative) {
  double s = 0;
  for (int k = derivative; k < 6; ++k) {
    double f = 1;
    for (int m = 0; m < derivative; ++m) f *= (k - m);
    s += f * c[k] * std::pow(t, k - derivative);
  }
  return s;
}
}  // namespace

TEST(Quartic, BoundaryConditionsAndLinearSolve) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2, 2), ut(0.1, 8);
  for (int trial = 0; trial < 1000; ++trial) {
    const double p0 = u(rng), v0 = u(rng), a0 = u(rng), p1 = u(rng), v1 = u(rng), T = ut(rng);
    const auto a = quartic_coefficients(p0, v0, a0, p1, v1, T);
    const std::array<double, 6> c{a[0], a[1], a[2], a[3], a[4], 0};
    const double scale = 1 + std::abs(p0) + std::abs(p1) + std::abs(v0) + std::abs(v1) + std::abs(a0);
    EXPECT_NEAR(poly(c, 0, 0), p0, 1e-12 * scale);
    EXPECT_NEAR(poly(c, 0, 1), v0, 1e-12 * scale);
    EXPECT_NEAR(poly(c, 0, 2), a0, 1e-12 * scale);
    EXPECT_NEAR(poly(c, T, 0), p1, 1e-12 * scale);
    EXPECT_NEAR(poly(c, T, 1), v1, 1e-12 * scale);
    // Oracle: the 5x5 system of eqs. 2-6 solved by Eigen.
    Eigen::Matrix<double, 5, 5> A;
    A << 1, 0, 0, 0, 0,  //
        1, T, T * T, T * T * T, T * T * T * T,  //
        0, 1, 0, 0, 0,  //
        0, 1, 2 * T, 3 * T * T, 4 * T * T * T,  //
        0, 0, 2, 0, 0;
    Eigen::Matrix<double, 5, 1> b(p0, p1, v0, v1, a0);
    const Eigen::Matrix<double, 5, 1> sol = A.fullPivLu().solve(b);
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(a[k], sol[k], 1e-9 * (1 + std::abs(sol[k])));
  }
}

TEST(Quintic, BoundaryConditionsAndLinearSolve) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-2, 2), ut(0.1, 8);
  for (int trial = 0; trial < 1000; ++trial) {
    const double p0 = u(rng), v0 = u(rng), a0 = u(rng), p1 = u(rng), v1 = u(rng), a1 = u(rng),
                 T = ut(rng);
    const auto c = quintic_coefficients(p0, v0, a0, p1, v1, a1, T);
    const double scale = 1 + std::abs(p0) + std::abs(p1) + std::abs(v0) + std::abs(v1) +
                         std::abs(a0) + std::abs(a1);
    EXPECT_NEAR(poly(c, 0, 0), p0, 1e-12 * scale);
    EXPECT_NEAR(poly(c, 0, 1), v0, 1e-12 * scale);
    EXPECT_NEAR(poly(c, 0, 2), a0, 1e-12 * scale);
    EXPECT_NEAR(poly(c, T, 0), p1, 1e-12 * scale);
    EXPECT_NEAR(poly(c, T, 1), v1, 1e-12 * scale);
    EXPECT_NEAR(poly(c, T, 2), a1, 1e-12 * scale);
    Eigen::Matrix<double, 6, 6> A;
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 6; ++k) {
        const double t = r < 3 ? 0.0 : T;
        const int d = r % 3;
        double f = 1;
        for (int m = 0; m < d; ++m) f *= (k - m);
        A(r, k) = k < d ? 0.0 : f * std::pow(t, k - d);
      }
    Eigen::Matrix<double, 6, 1> b;
    b << p0, v0, a0, p1, v1, a1;
    const Eigen::Matrix<double, 6, 1> sol = A.fullPivLu().solve(b);
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(c[k], sol[k], 1e-9 * (1 + std::abs(sol[k])));
  }
}

// Through via points: positions and velocities as given, acceleration
// continuous, zero velocity and acceleration at both ends; m_p = 0, 1, 3.
TEST(Trajectory, ViaPointsContinuity) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-3, 3), uv(-0.8, 0.8), ut(0.1, 8);
  for (int mp : {0, 1, 3}) {
    for (int trial = 0; trial < 200; ++trial) {
      const int n = 3;
      std::vector<double> qs(n), qf(n), qv(n * mp), qdv(n * mp), T(mp + 1);
      for (auto* v : {&qs, &qf, &qv}) for (double& e : *v) e = u(rng);
      for (double& e : qdv) e = uv(rng);
      for (double& e : T) e = ut(rng);
      const Trajectory<double> tr(n, mp, qs.data(), qv.data(), qdv.data(), qf.data(), T.data());
      ASSERT_EQ(tr.segments(), mp + 1);
      double q[3], qd[3], qdd[3], q2[3], qd2[3], qdd2[3];
      tr.evaluate(0, 0.0, q, qd, qdd);
      for (int j = 0; j < n; ++j) {
        EXPECT_NEAR(q[j], qs[j], 1e-12);
        EXPECT_NEAR(qd[j], 0, 1e-12);
        EXPECT_NEAR(qdd[j], 0, 1e-12);
      }
      for (int s = 0; s < mp; ++s) {
        tr.evaluate(s, T[s], q, qd, qdd);
        tr.evaluate(s + 1, 0.0, q2, qd2, qdd2);
        for (int j = 0; j < n; ++j) {
          EXPECT_NEAR(q[j], qv[s * n + j], 1e-9 * (1 + std::abs(q[j])));
          EXPECT_NEAR(q2[j], qv[s * n + j], 1e-12);
          EXPECT_NEAR(qd[j], qdv[s * n + j], 1e-9 * (1 + std::abs(qd[j])));
          EXPECT_NEAR(qd2[j], qdv[s * n + j], 1e-12);
          EXPECT_NEAR(qdd[j], qdd2[j], 1e-9 * (1 + std::abs(qdd[j])));
        }
      }
      tr.evaluate(mp, T[mp], q, qd, qdd);
      for (int j = 0; j < n; ++j) {
        EXPECT_NEAR(q[j], qf[j], 1e-9);
        EXPECT_NEAR(qd[j], 0, 1e-9);
        EXPECT_NEAR(qdd[j], 0, 1e-8);
      }
      // Global time agrees with segment-local time.
      double total = 0;
      for (double t : T) total += t;
      EXPECT_NEAR(tr.total_duration(), total, 1e-12);
      tr.evaluate_at(T[0] * 0.5, q, qd, qdd);
      tr.evaluate(0, T[0] * 0.5, q2, qd2, qdd2);
      for (int j = 0; j < n; ++j) EXPECT_DOUBLE_EQ(q[j], q2[j]);
    }
  }
}

// Velocity and acceleration are the derivatives of position (central differences).
TEST(Trajectory, DerivativesMatchFiniteDifferences) {
  const double qs[3] = {0.1, 0.2, 0.3}, qf[3] = {-1, 2, 0.5}, qv[3] = {0.5, -0.5, 1};
  const double qdv[3] = {0.3, -0.2, 0.1}, T[2] = {1.3, 2.1};
  const Trajectory<double> tr(3, 1, qs, qv, qdv, qf, T);
  const double h = 1e-5;
  for (int s = 0; s < 2; ++s)
    for (double frac : {0.1, 0.37, 0.8}) {
      const double t = frac * T[s];
      double qp[3], qm[3], qd[3], qdd[3], qdp[3], qdm[3];
      tr.evaluate(s, t + h, qp, qdp, nullptr);
      tr.evaluate(s, t - h, qm, qdm, nullptr);
      tr.evaluate(s, t, nullptr, qd, qdd);
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(qd[j], (qp[j] - qm[j]) / (2 * h), 1e-7);
        EXPECT_NEAR(qdd[j], (qdp[j] - qdm[j]) / (2 * h), 1e-7);
      }
    }
}
