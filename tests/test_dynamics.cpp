// Dynamics invariants on the Panda and on random chains (fixed seeds).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/inertia.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using rclrc::test::randomChain;
using rclrc::test::randomVector;
using rclrc::test::relErr;

namespace {

std::vector<Model> models() {
  std::vector<Model> ms = test::pandaAndChains({1, 2, 3, 6, 7, 9, 12}, 11, [](int n) { return n % 3 == 0; });
  for (const char* arm : {"ur5e", "iiwa14", "gen3"}) ms.push_back(Model::fromName(arm));  // iiwa: armature
  Model rotor = randomChain(5, 19, true);
  rotor.armature = (VectorX(5) << 0.3, 0.0, 1.2, 0.05, 2.0).finished();
  ms.push_back(rotor);
  return ms;
}

}  // namespace

TEST(PandaSanity, FlangeAtZeroAndGravityOnJoint1) {
  const Model m = Model::panda();
  Data d(m);
  forwardKinematics(m, d, VectorX::Zero(7));
  const Vec3 p = flangePose(d).topRightCorner<3, 1>();
  EXPECT_NEAR(p.x(), 0.088, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), 0.926, 1e-12);
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) EXPECT_NEAR(gravityTorque(m, d, randomVector(7, rng, 2.5))[0], 0.0, 1e-12);
}

TEST(DynamicsInvariants, MassMatrixSymmetricPositiveAndEqualsRneaColumns) {
  for (const Model& m : models()) {
    Data d(m);
    const int n = m.dof();
    std::mt19937 rng(42);
    for (int k = 0; k < 5; ++k) {
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0);
      const MatrixX M = crba(m, d, q);
      EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixX>(M).eigenvalues().minCoeff(), 0.0);
      const VectorX g = gravityTorque(m, d, q);
      for (int j = 0; j < n; ++j) {
        const VectorX col = rnea(m, d, q, VectorX::Zero(n), VectorX::Zero(n), VectorX::Unit(n, j)) - g;
        EXPECT_LT(relErr(col, M.col(j)), 1e-12) << m.name;
      }
      // C(q, 0) = 0 and Ṁ = C + Cᵀ by central differences.
      EXPECT_LT(coriolisMatrix(m, d, q, VectorX::Zero(n)).cwiseAbs().maxCoeff(), 1e-14);
      const MatrixX C = coriolisMatrix(m, d, q, qd);
      const double h = 1e-6;
      const MatrixX Mp = crba(m, d, q + h * qd), Mm = crba(m, d, q - h * qd);
      const MatrixX Mdot = (Mp - Mm) / (2 * h);
      EXPECT_LT(relErr(Mdot, MatrixX(C + C.transpose())), 1e-7) << m.name;
      // Generalized RNEA: M ζ̇ + C ζ + G.
      const VectorX z = randomVector(n, rng), zd = randomVector(n, rng);
      const VectorX expect = M * zd + C * z + g;
      EXPECT_LT(relErr(rnea(m, d, q, qd, z, zd), expect), 1e-12) << m.name;
      // Forward ∘ inverse dynamics = identity.
      const VectorX qdd = randomVector(n, rng, 5.0);
      const VectorX tau = inverseDynamics(m, d, q, qd, qdd);
      EXPECT_LT(relErr(forwardDynamics(m, d, q, qd, tau), qdd), 1e-10) << m.name;
      // The articulated-body algorithm: the same q̈ without M.
      EXPECT_LT(relErr(forwardDynamicsAba(m, d, q, qd, tau), qdd), 1e-10) << m.name;
    }
  }
}

// The structured congruence Xᵀ I X equals the dense product for random transforms and inertias.
TEST(Spatial, CongruenceEqualsTheDenseProduct) {
  std::mt19937 rng(12);
  for (int k = 0; k < 50; ++k) {
    const Vec3 axis = randomVector(3, rng).normalized(), p = randomVector(3, rng, 0.5);
    const Transform X = Transform::fromPose(rotAxis(axis, randomVector(1, rng, 3.0)[0]), p);
    Vec10 W;
    W << 2.0, 0.1, -0.2, 0.3, 0.5, 0.6, 0.7, 0.01, -0.02, 0.03;
    const Mat6 I = spatialInertia(W + 0.1 * Vec10(randomVector(10, rng)).cwiseAbs());
    const Mat6 dense = X.matrix().transpose() * I * X.matrix();
    EXPECT_LT((X.congruence(I) - dense).cwiseAbs().maxCoeff(), 1e-13 * dense.cwiseAbs().maxCoeff());
  }
}

// ABA against the CRBA + Cholesky forward dynamics on the arms with armature (iiwa), friction and prismatic
// chains, at random states and torques.
TEST(Dynamics, ArticulatedBodyEqualsCompositeRigidBody) {
  std::vector<Model> ms = models();
  for (const char* name : {"iiwa14", "gen3", "ur5e"}) ms.push_back(Model::fromName(name));
  for (Model& m : ms) {
    const int n = m.dof();
    if (m.friction.viscous.size() == n) m.friction.viscous.setConstant(0.3);  // friction enters both alike
    Data d(m), d2(m);
    std::mt19937 rng(8);
    for (int k = 0; k < 20; ++k) {
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0), tau = randomVector(n, rng, 20.0);
      const VectorX a = forwardDynamics(m, d, q, qd, tau);
      const VectorX b = forwardDynamicsAba(m, d2, q, qd, tau);
      // Compare in torque units, M(a − b): q̈ itself is ill-conditioned along M's light directions.
      EXPECT_LT((d.M * (a - b)).norm(), 1e-11 * std::max(1.0, tau.norm())) << m.name;
    }
  }
}

// ABA on joint axes other than z (URDF joints may have any unit axis): chains whose axes cycle through z,
// random, −z, x and −y, so that both the unit-axis path (s_i = e_k: k = 2, 0, 5, 3) and the general path run,
// against CRBA + Cholesky. Forcing the general path everywhere (S_unit = −1) gives the same q̈ bit for bit:
// the products with an exact unit vector only add zeros.
TEST(Dynamics, ArticulatedBodyOnGeneralAxes) {
  for (int n : {1, 3, 6, 7, 10}) {
    for (unsigned seed : {31u, 32u}) {
      Model m = randomChain(n, seed + static_cast<unsigned>(n), true);
      std::mt19937 rng(seed);
      for (int i = 0; i < n; ++i) {
        Vec3& axis = m.joints[i].axis;
        switch (i % 5) {
          case 0: break;  // z
          case 1: axis = Vec3(randomVector(3, rng)).normalized(); break;
          case 2: axis = -Vec3::UnitZ(); break;
          case 3: axis = Vec3::UnitX(); break;
          default: axis = -Vec3::UnitY(); break;
        }
      }
      m.armature = randomVector(n, rng, 0.2).cwiseAbs();
      Data d(m), d_aba(m), d_general(m);
      int unit = 0;
      for (int i = 0; i < n; ++i) unit += d_aba.S_unit[i] >= 0;
      EXPECT_EQ(unit, (n + 4) / 5 + (n + 1) / 5);  // the joints on +z and +x
      std::fill(d_general.S_unit.begin(), d_general.S_unit.end(), -1);
      for (int k = 0; k < 10; ++k) {
        const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0), tau = randomVector(n, rng, 20.0);
        const VectorX a = forwardDynamics(m, d, q, qd, tau);
        const VectorX b = forwardDynamicsAba(m, d_aba, q, qd, tau);
        EXPECT_LT((d.M * (a - b)).norm(), 1e-11 * std::max(1.0, tau.norm())) << m.name;
        EXPECT_EQ(forwardDynamicsAba(m, d_general, q, qd, tau), b) << m.name;
      }
    }
  }
}

// Armature I_a: M gains diag(I_a), RNEA gains I_a ζ̇ and nothing else; zero armature is bit for bit the model
// without it.
TEST(DynamicsArmature, DiagonalTermOnlyAndZeroIsExact) {
  Model plain = Model::fromName("iiwa14");
  const VectorX Ia = plain.armature;
  plain.armature.setZero();
  Model rotor = plain;
  rotor.armature = Ia;
  Model none = plain;
  none.armature.resize(0);  // as before armature existed
  Data d0(plain), d1(rotor), d2(none);
  std::mt19937 rng(4);
  for (int k = 0; k < 10; ++k) {
    const VectorX q = randomVector(7, rng, 2.0), qd = randomVector(7, rng, 2.0), z = randomVector(7, rng),
                  zd = randomVector(7, rng, 4.0);
    const MatrixX M0 = crba(plain, d0, q);
    EXPECT_EQ(M0, crba(none, d2, q));
    MatrixX diff = crba(rotor, d1, q) - M0;
    EXPECT_LT((diff - MatrixX(Ia.asDiagonal())).cwiseAbs().maxCoeff(), 1e-14);
    const VectorX t0 = rnea(plain, d0, q, qd, z, zd);
    EXPECT_EQ(t0, rnea(none, d2, q, qd, z, zd));
    EXPECT_LT((rnea(rotor, d1, q, qd, z, zd) - t0 - Ia.cwiseProduct(zd)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(coriolisMatrix(rotor, d1, q, qd), coriolisMatrix(plain, d0, q, qd));
    EXPECT_EQ(gravityTorque(rotor, d1, q), gravityTorque(plain, d0, q));
  }
}
