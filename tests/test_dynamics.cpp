// Dynamics invariants on the Panda and on random chains (fixed seeds).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "../src/dynamics/aba_kernel.hpp"
#include "../src/spatial/cpu.hpp"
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

// The AVX2 articulated-body pass (src/dynamics/aba_avx2.cpp, what forwardDynamicsAba runs where the CPU has it)
// against the portable one, forwardDynamicsAbaGeneric, on every model of the suite, on chains of up to 56
// bodies, on general and unit axes with armature, on a tilted gravity and with the friction's exact sign, tanh
// and Stribeck term, at fast and near-zero speeds: the same q̈ to rounding (in torque units, as above: 1e-12 up
// to 12 bodies, and within 5× of the portable pass's own distance to CRBA + Cholesky), and the same bits on a
// rerun. The same sums in another order, one rounding per fused multiply-add.
TEST(Dynamics, ArticulatedBodyAvx2EqualsPortable) {
  if (!cpu::avx2()) GTEST_SKIP() << "no AVX2 pass here (" << cpu::variant() << ")";
  std::vector<Model> ms = models();
  for (int n : {14, 28, 56}) ms.push_back(randomChain(n, 40u + static_cast<unsigned>(n), true));
  Model smooth = Model::panda(), stribeck = Model::panda();  // the built-in Panda has the exact sign
  smooth.friction.smoothing.setConstant(0.01);                 // the study's tanh(q̇/0.01)
  smooth.name = "panda, tanh";
  stribeck.friction.smoothing.setConstant(0.01);
  stribeck.friction.stribeck = 0.5 * stribeck.friction.coulomb;
  stribeck.name = "panda, Stribeck";
  ms.push_back(smooth);
  ms.push_back(stribeck);
  for (unsigned seed : {51u, 52u}) {
    Model m = randomChain(8, seed, true);
    std::mt19937 rng(seed);
    for (int i = 0; i < m.dof(); i += 2) m.joints[i].axis = Vec3(randomVector(3, rng)).normalized();
    m.armature = randomVector(m.dof(), rng, 0.2).cwiseAbs();
    m.gravity = randomVector(3, rng, 9.81);
    ms.push_back(m);
  }
  double worst = 0.0;
  for (Model& m : ms) {
    const int n = m.dof();
    if (m.friction.viscous.size() == n) m.friction.viscous.setConstant(0.3);
    Data d(m), d_generic(m);
    std::mt19937 rng(61);
    double err_max = 0.0, ref_max = 0.0;
    for (int k = 0; k < 20; ++k) {
      const VectorX q = randomVector(n, rng, 3.0), tau = randomVector(n, rng, 20.0);
      const VectorX qd = randomVector(n, rng, k % 2 ? 2.0 : 0.02);  // also near the Coulomb shape's slope
      const VectorX a = forwardDynamicsAba(m, d, q, qd, tau);
      const VectorX b = forwardDynamicsAbaGeneric(m, d_generic, q, qd, tau);
      const VectorX c = forwardDynamics(m, d_generic, q, qd, tau);  // CRBA + Cholesky: M in d_generic
      const double scale = std::max(1.0, tau.norm());
      const double err = (d_generic.M * (a - b)).norm() / scale, ref = (d_generic.M * (c - b)).norm() / scale;
      err_max = std::max(err_max, err);
      ref_max = std::max(ref_max, ref);
      if (n <= 12) {
        EXPECT_LT(err, 1e-12) << m.name << " n = " << n;
      }
      EXPECT_EQ(forwardDynamicsAba(m, d, q, qd, tau), a) << m.name;  // deterministic
    }
    // Long chains: M's conditioning grows, and the two passes then differ by about what the portable pass
    // and CRBA + Cholesky differ by.
    EXPECT_LT(err_max, 5.0 * ref_max + 1e-14) << m.name << " n = " << n;
    worst = std::max(worst, err_max);
  }
  std::printf("worst ‖M (q̈_avx2 − q̈_portable)‖ / max(1, ‖τ‖): %.2e\n", worst);
}

// The AVX2 pass's joint angles and friction shapes: libmvec's sin, cos and tanh within 4 ulp of std::sin,
// std::cos and std::tanh (glibc's bound for them), for every count up to 13 (the tails of 1–3 after each group of
// four), over ±50 (angles) and ±5 (tanh's q̇/ε), and tanh in place.
TEST(Dynamics, VectorMathWithinFourUlp) {
  if (!cpu::avx2()) GTEST_SKIP() << "no AVX2 pass here (" << cpu::variant() << ")";
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> angle(-50.0, 50.0), arg(-5.0, 5.0);
  // |y − e| in units of the ulp of e (a value near 0 has its own small ulp).
  auto ulps = [](double y, double e) {
    return std::abs(y - e) / std::max(std::nextafter(std::abs(e), 2.0) - std::abs(e), 5e-324);
  };
  double worst = 0.0;
  for (int n = 1; n <= 13; ++n)
    for (int rep = 0; rep < 200; ++rep) {
      std::vector<double> q(n), s(n, -9.0), c(n, -9.0), x(n), t(n);
      for (double& v : q) v = angle(rng);
      for (double& v : x) v = arg(rng);
      if (rep == 0) q[0] = x[0] = 0.0;
      aba::sinCosAvx2(n, q.data(), s.data(), c.data());
      t = x;
      aba::tanhAvx2(n, t.data(), t.data());
      for (int i = 0; i < n; ++i) {
        const double us = ulps(s[i], std::sin(q[i])), uc = ulps(c[i], std::cos(q[i])), ut = ulps(t[i], std::tanh(x[i]));
        worst = std::max({worst, us, uc, ut});
        EXPECT_LE(us, 4.0) << q[i];
        EXPECT_LE(uc, 4.0) << q[i];
        EXPECT_LE(ut, 4.0) << x[i];
      }
    }
  std::printf("worst: %.1f ulp\n", worst);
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
