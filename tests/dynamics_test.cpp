// Newton-Euler against the closed-form M(q), G(q) of formulation.md (Coriolis
// from the Christoffel symbols of M), the paper's static torques, and the
// power balance tau . qd = dE/dt for 3 and 5 links.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "armplan/model/robot.hpp"

using namespace armplan;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

constexpr double g = 9.81;

Robot arm3(double a, double b, double c, double m1, double m2, double m3) {
  Robot r;
  r.lengths = {a, b, c};
  r.masses = {m1, m2, m3};
  r.torque_limits = {1, 1, 1};
  r.gravity = g;
  return r;
}

Matrix3d mass_matrix(const Robot& r, const Vector3d& q) {
  const double a = r.lengths[0], b = r.lengths[1], c = r.lengths[2];
  const double m1 = r.masses[0], m2 = r.masses[1], m3 = r.masses[2];
  const double c2 = std::cos(q[1]), c3 = std::cos(q[2]), c23 = std::cos(q[1] + q[2]);
  Matrix3d M;
  M(2, 2) = m3 * c * c;
  M(1, 2) = m3 * c * c + m3 * b * c * c3;
  M(1, 1) = (m2 + m3) * b * b + m3 * c * c + 2 * m3 * b * c * c3;
  M(0, 2) = m3 * c * c + m3 * a * c * c23 + m3 * b * c * c3;
  M(0, 1) = (m2 + m3) * b * b + m3 * c * c + (m2 + m3) * a * b * c2 + m3 * a * c * c23 +
            2 * m3 * b * c * c3;
  M(0, 0) = (m1 + m2 + m3) * a * a + (m2 + m3) * b * b + m3 * c * c + 2 * (m2 + m3) * a * b * c2 +
            2 * m3 * a * c * c23 + 2 * m3 * b * c * c3;
  M(1, 0) = M(0, 1);
  M(2, 0) = M(0, 2);
  M(2, 1) = M(1, 2);
  return M;
}

Vector3d gravity_vector(const Robot& r, const Vector3d& q) {
  const double a = r.lengths[0], b = r.lengths[1], c = r.lengths[2];
  const double m1 = r.masses[0], m2 = r.masses[1], m3 = r.masses[2];
  const double p1 = q[0], p2 = q[0] + q[1], p3 = q[0] + q[1] + q[2];
  return {g * ((m1 + m2 + m3) * a * std::cos(p1) + (m2 + m3) * b * std::cos(p2) + m3 * c * std::cos(p3)),
          g * ((m2 + m3) * b * std::cos(p2) + m3 * c * std::cos(p3)), g * m3 * c * std::cos(p3)};
}

// c_i = sum_jk Gamma_ijk qd_j qd_k with dM/dq by central differences of the closed form.
Vector3d coriolis(const Robot& r, const Vector3d& q, const Vector3d& qd) {
  const double h = 1e-6;
  Matrix3d dM[3];
  for (int k = 0; k < 3; ++k) {
    Vector3d e = Vector3d::Zero();
    e[k] = h;
    dM[k] = (mass_matrix(r, q + e) - mass_matrix(r, q - e)) / (2 * h);
  }
  Vector3d c = Vector3d::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        c[i] += 0.5 * (dM[k](i, j) + dM[j](i, k) - dM[i](j, k)) * qd[j] * qd[k];
  return c;
}

Vector3d rnea(const Robot& r, const Vector3d& q, const Vector3d& qd, const Vector3d& qdd) {
  Vector3d tau;
  inverse_dynamics(r, q.data(), qd.data(), qdd.data(), tau.data());
  return tau;
}

}  // namespace

TEST(Dynamics, PaperStaticTorquesArmHorizontal) {
  const Robot r = arm3(1, 1, 0.5, 1, 1, 0.5);
  const Vector3d tau = rnea(r, Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero());
  // formulation.md: 41.7 / 17.2 / 2.45 Nm (hand: 9.81 x 4.25, 9.81 x 1.75, 9.81 x 0.25)
  EXPECT_NEAR(tau[0], 9.81 * 4.25, 1e-12);
  EXPECT_NEAR(tau[1], 9.81 * 1.75, 1e-12);
  EXPECT_NEAR(tau[2], 9.81 * 0.25, 1e-12);
}

TEST(Dynamics, NewtonEulerMatchesClosedForm) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-3, 3), ul(0.2, 2), um(0.1, 3);
  for (int trial = 0; trial < 500; ++trial) {
    const Robot r = arm3(ul(rng), ul(rng), ul(rng), um(rng), um(rng), um(rng));
    const Vector3d q(u(rng), u(rng), u(rng)), qd(u(rng), u(rng), u(rng)), qdd(u(rng), u(rng), u(rng));
    const Vector3d G = gravity_vector(r, q);
    const Matrix3d M = mass_matrix(r, q);
    // gravity alone
    EXPECT_LT((rnea(r, q, Vector3d::Zero(), Vector3d::Zero()) - G).norm(), 1e-10 * (1 + G.norm()));
    // the columns of M: tau(q, 0, e_k) - G
    for (int k = 0; k < 3; ++k) {
      const Vector3d col = rnea(r, q, Vector3d::Zero(), Vector3d::Unit(k)) - G;
      EXPECT_LT((col - M.col(k)).norm(), 1e-10 * (1 + M.norm()));
    }
    // full equation of motion
    const Vector3d expected = M * qdd + coriolis(r, q, qd) + G;
    const Vector3d got = rnea(r, q, qd, qdd);
    EXPECT_LT((got - expected).norm(), 1e-6 * (1 + expected.norm())) << "trial " << trial;
  }
}

// Power balance: tau . qd = dE/dt, E = sum_k m_k (|p_k'|^2 / 2 + g y_k), along
// q(t) = q + qd t + qdd t^2 / 2; velocities and dE/dt by central differences
// of forward kinematics alone.
TEST(Dynamics, PowerBalance) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(-2, 2), ul(0.3, 1.5), um(0.2, 2);
  for (int n : {2, 3, 5}) {
    for (int trial = 0; trial < 100; ++trial) {
      Robot r;
      for (int k = 0; k < n; ++k) {
        r.lengths.push_back(ul(rng));
        r.masses.push_back(um(rng));
        r.torque_limits.push_back(1);
      }
      std::vector<double> q(n), qd(n), qdd(n), tau(n);
      for (int k = 0; k < n; ++k) {
        q[k] = u(rng);
        qd[k] = u(rng);
        qdd[k] = u(rng);
      }
      auto energy = [&](double t) {
        std::vector<double> qt(n), vt(n), qa(n), qb(n);
        for (int k = 0; k < n; ++k) {
          qt[k] = q[k] + qd[k] * t + 0.5 * qdd[k] * t * t;
          vt[k] = qd[k] + qdd[k] * t;
        }
        const double h = 1e-5;
        for (int k = 0; k < n; ++k) {
          qa[k] = qt[k] + vt[k] * h;
          qb[k] = qt[k] - vt[k] * h;
        }
        std::vector<Vec2<double>> p(n), pa(n), pb(n);
        forward_kinematics(r, qt.data(), p.data());
        forward_kinematics(r, qa.data(), pa.data());
        forward_kinematics(r, qb.data(), pb.data());
        double E = 0;
        for (int k = 0; k < n; ++k) {
          const double vx = (pa[k].x - pb[k].x) / (2 * h), vy = (pa[k].y - pb[k].y) / (2 * h);
          E += r.masses[k] * (0.5 * (vx * vx + vy * vy) + r.gravity * p[k].y);
        }
        return E;
      };
      const double dt = 1e-4;
      const double dEdt = (energy(dt) - energy(-dt)) / (2 * dt);
      inverse_dynamics(r, q.data(), qd.data(), qdd.data(), tau.data());
      double power = 0;
      for (int k = 0; k < n; ++k) power += tau[k] * qd[k];
      EXPECT_NEAR(power, dEdt, 1e-5 * (1 + std::abs(power))) << "n " << n << " trial " << trial;
    }
  }
}
