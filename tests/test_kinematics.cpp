// Kinematics and energy: the flange Jacobian and J̇ q̇ against finite differences of the flange pose, and
// energy conservation of a free frictionless chain under RK4 at the integrator's order.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "rclrc/dynamics/dynamics.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using rclrc::test::randomChain;
using rclrc::test::randomVector;
using rclrc::test::relErr;

namespace {

using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

std::vector<Model> models() {
  return test::pandaAndChains({2, 3, 5, 7}, 101, [](int) { return true; });
}

bool hasPrismatic(const Model& m) {
  for (const Joint& j : m.joints)
    if (j.type == JointType::Prismatic) return true;
  return false;
}

Eigen::Matrix4d poseAt(const Model& m, Data& d, const VectorX& q) {
  forwardKinematics(m, d, q);
  return flangePose(d);
}

/// vee of the skew-symmetric part of A: A ≈ w^ -> w.
Vec3 vee(const Mat3& A) {
  const Mat3 S = 0.5 * (A - A.transpose());
  return Vec3(S(2, 1), S(0, 2), S(1, 0));
}

/// Flange Jacobian by central differences of flangePose: linear rows = dp/dq_j, angular rows from
/// (R(q + h e_j) - R(q - h e_j)) R(q)^T / 2h = w_j^.
Mat6X numericJacobian(const Model& m, Data& d, const VectorX& q, double h) {
  const int n = m.dof();
  const Mat3 R0 = poseAt(m, d, q).topLeftCorner<3, 3>();
  Mat6X J(6, n);
  for (int j = 0; j < n; ++j) {
    const Eigen::Matrix4d Tp = poseAt(m, d, q + h * VectorX::Unit(n, j));
    const Eigen::Matrix4d Tm = poseAt(m, d, q - h * VectorX::Unit(n, j));
    J.col(j).head<3>() =
        vee((Tp.topLeftCorner<3, 3>() - Tm.topLeftCorner<3, 3>()) * R0.transpose() / (2 * h));
    J.col(j).tail<3>() = (Tp.topRightCorner<3, 1>() - Tm.topRightCorner<3, 1>()) / (2 * h);
  }
  return J;
}

/// Total energy drift max_t |E(t) - E(0)| of the free chain (tau = 0, no friction) under RK4 with step dt.
double rk4EnergyDrift(const Model& m, const VectorX& q0, const VectorX& qd0, double T, double dt) {
  Data d(m);
  const int n = m.dof();
  const VectorX tau = VectorX::Zero(n);
  auto energy = [&](const VectorX& q, const VectorX& qd) {
    return kineticEnergy(m, d, q, qd) + potentialEnergy(m, d, q);
  };
  auto accel = [&](const VectorX& q, const VectorX& qd) -> VectorX {
    return forwardDynamics(m, d, q, qd, tau);
  };
  VectorX q = q0, qd = qd0;
  const double E0 = energy(q, qd);
  double drift = 0.0;
  const int steps = static_cast<int>(std::lround(T / dt));
  for (int k = 0; k < steps; ++k) {
    const VectorX k1q = qd, k1v = accel(q, qd);
    const VectorX k2q = qd + 0.5 * dt * k1v, k2v = accel(q + 0.5 * dt * k1q, k2q);
    const VectorX k3q = qd + 0.5 * dt * k2v, k3v = accel(q + 0.5 * dt * k2q, k3q);
    const VectorX k4q = qd + dt * k3v, k4v = accel(q + dt * k3q, k4q);
    q += dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
    qd += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    drift = std::max(drift, std::abs(energy(q, qd) - E0));
  }
  return drift;
}

}  // namespace

TEST(FlangeJacobian, PandaAtZeroByHand) {
  const Model m = Model::panda();
  Data d(m);
  flangeJacobian(m, d, VectorX::Zero(7), VectorX::Zero(7));
  // Joint 1 axis z0 through the origin, flange at (0.088, 0, 0.926): linear column z0 x p = (0, 0.088, 0).
  EXPECT_LT(relErr(d.J.col(0), (Vec6() << 0, 0, 1, 0, 0.088, 0).finished()), 1e-15);
  // Joint 7 axis points down (-z0) through the flange: angular -z0, no linear part.
  EXPECT_LT(relErr(d.J.col(6), (Vec6() << 0, 0, -1, 0, 0, 0).finished()), 1e-15);
  EXPECT_LT(d.Jdot_qd.norm(), 1e-15);
}

TEST(FlangeJacobian, EqualsFiniteDifferencesOfFlangePose) {
  int prismatic_models = 0;
  for (const Model& m : models()) {
    prismatic_models += hasPrismatic(m);
    Data d(m);
    const int n = m.dof();
    std::mt19937 rng(5);
    for (int k = 0; k < 5; ++k) {
      const VectorX q = randomVector(n, rng, 2.5), qd = randomVector(n, rng, 1.5);
      const Mat6X Jn = numericJacobian(m, d, q, 1e-6);
      flangeJacobian(m, d, q, qd);
      EXPECT_LT(relErr(d.J, Jn), 1e-8) << m.name;
    }
  }
  EXPECT_GE(prismatic_models, 2);  // the random chains exercise prismatic columns
}

TEST(FlangeJacobian, JdotQdEqualsFiniteDifferenceAlongQd) {
  for (const Model& m : models()) {
    Data d(m);
    const int n = m.dof();
    std::mt19937 rng(9);
    for (int k = 0; k < 5; ++k) {
      const VectorX q = randomVector(n, rng, 2.5), qd = randomVector(n, rng, 1.5);
      const double h = 1e-6;
      flangeJacobian(m, d, q + h * qd, qd);
      const Mat6X Jp = d.J;
      flangeJacobian(m, d, q - h * qd, qd);
      const Mat6X Jm = d.J;
      const Vec6 expected = (Jp - Jm) * qd / (2 * h);  // d/dt (J q̇) at q̈ = 0
      flangeJacobian(m, d, q, qd);
      EXPECT_LT(relErr(d.Jdot_qd, expected), 1e-7) << m.name;
      EXPECT_GT(expected.norm(), 1e-3) << m.name;  // a nontrivial comparison
    }
  }
}

TEST(EnergyConservation, FreeChainRk4ErrorShrinksAtFourthOrder) {
  for (Model m : models()) {
    const int n = m.dof();
    m.friction.viscous.setZero();
    m.friction.coulomb.setZero();
    m.friction.offset.setZero();
    std::mt19937 rng(13);
    const VectorX q0 = randomVector(n, rng, 1.5), qd0 = randomVector(n, rng, 2.0);
    Data d(m);
    const double E_scale = kineticEnergy(m, d, q0, qd0) + std::abs(potentialEnergy(m, d, q0)) + 1.0;
    // Shrink the step until the drift is small (asymptotic regime), then halve it once more.
    const double T = 1.0;
    double dt = 0.02, e1 = rk4EnergyDrift(m, q0, qd0, T, dt);
    while (e1 > 1e-7 * E_scale && dt > 1e-4) e1 = rk4EnergyDrift(m, q0, qd0, T, dt /= 2);
    const double e2 = rk4EnergyDrift(m, q0, qd0, T, dt / 2);
    EXPECT_LT(e1, 1e-7 * E_scale) << m.name;
    EXPECT_GT(e2, 1e-11 * E_scale) << m.name << ": drift at roundoff level, order not measurable";
    EXPECT_GE(e1 / e2, 8.0) << m.name << ": dt " << dt << ", drift " << e1 << " -> " << e2;
    std::printf("%s dt %.2e drift %.3e -> %.3e ratio %.2f\n", m.name.c_str(), dt, e1, e2, e1 / e2);
  }
}
