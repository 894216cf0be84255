// Regressor identities on the Panda and random chains (fixed seeds).
#include <gtest/gtest.h>

#include <random>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/regressors/regressors.hpp"
#include "../src/regressors/products_kernel.hpp"
#include "../src/regressors/zeros_kept.hpp"
#include "../src/spatial/cpu.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using rclrc::test::randomChain;
using rclrc::test::randomVector;
using rclrc::test::relErr;

namespace {
std::vector<Model> models() {
  std::vector<Model> ms = test::pandaAndChains({1, 2, 4, 7, 9, 12}, 101, [](int n) { return n % 2 == 0; });
  for (const char* arm : {"ur5e", "iiwa14", "gen3"}) ms.push_back(Model::fromName(arm));  // iiwa: armature
  Model rotor = randomChain(6, 131, true);  // armature on revolute and prismatic joints
  rotor.armature = (VectorX(6) << 0.4, 0.0, 1.5, 0.02, 0.3, 0.7).finished();
  ms.push_back(rotor);
  return ms;
}
// models() and a chain whose gravity is not along an axis (every component of a^g nonzero).
std::vector<Model> modelsAndTiltedGravity() {
  std::vector<Model> ms = models();
  Model tilted = randomChain(5, 141, true);
  tilted.gravity = Vec3(1.5, -2.5, -9.2);
  ms.push_back(tilted);
  return ms;
}
}  // namespace

TEST(Regressors, SlotineLiMomentumCoriolisGravityFriction) {
  for (const Model& m : models()) {
    Data d(m);
    RegressorData rd(m);
    const int n = m.dof();
    const VectorX W = m.inertialParameters();
    std::mt19937 rng(7);
    for (int k = 0; k < 5; ++k) {
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0);
      const VectorX z = randomVector(n, rng, 2.0), zd = randomVector(n, rng, 4.0);
      const VectorX tau = rnea(m, d, q, qd, z, zd);
      EXPECT_LT(relErr(VectorX(regressor(m, rd, q, qd, z, zd) * W), tau), 1e-12) << m.name;
      const VectorX tau_id = rnea(m, d, q, qd, qd, zd);
      EXPECT_LT(relErr(VectorX(regressor(m, rd, q, qd, qd, zd) * W), tau_id), 1e-12) << m.name;
      momentumRegressors(m, rd, q, qd);
      const MatrixX M = crba(m, d, q);
      const MatrixX C = coriolisMatrix(m, d, q, qd);
      const VectorX G = gravityTorque(m, d, q);
      EXPECT_LT(relErr(VectorX(rd.Y1 * W), VectorX(M * qd)), 1e-12) << m.name;
      EXPECT_LT(relErr(VectorX(rd.Y2 * W), VectorX(C.transpose() * qd)), 1e-12) << m.name;
      EXPECT_LT(relErr(VectorX(rd.YG * W), G), 1e-12) << m.name;
      const MatrixX YG = rd.YG;
      EXPECT_LT(relErr(gravityRegressor(m, rd, q), YG), 1e-14);
      EXPECT_LT(
          relErr(VectorX(frictionRegressor(m, rd, qd) * m.frictionParameters()), frictionTorque(m, d, qd)),
          1e-14);
    }
  }
}

TEST(Regressors, CoriolisTransposeRegressorIsMdotMinusC) {
  // Φ2 W = Ṁ q̇ − C q̇ (Ṁ by central differences).
  for (const Model& m : models()) {
    Data d(m);
    RegressorData rd(m);
    const int n = m.dof();
    std::mt19937 rng(9);
    const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0);
    const double h = 1e-6;
    const MatrixX Mp = crba(m, d, q + h * qd), Mm = crba(m, d, q - h * qd);
    const VectorX expect = (Mp - Mm) / (2 * h) * qd - coriolisMatrix(m, d, q, qd) * qd;
    momentumRegressors(m, rd, q, qd);
    EXPECT_LT(relErr(VectorX(rd.Y2 * m.inertialParameters()), expect), 1e-6) << m.name;
  }
}

TEST(Regressors, OnePassEqualsSeparateCallsBitForBit) {
  // controlAndMomentumRegressors (the control step's single pass) against controlRegressor and
  // baseMomentumRegressors called apart, and those against the full regressors' selected columns, on the
  // chains, the arms and the armature chain; ζ ≠ q̇ and ζ = q̇. The outputs start as garbage: every entry must
  // be written.
  std::mt19937 rng(77);
  for (const Model& m : models()) {
    const int n = m.dof();
    const BaseParameters bp = computeBaseParameters(m);
    const int N = bp.m + 3 * n;
    RegressorData rd1(m), rd2(m);
    for (int trial = 0; trial < 3; ++trial) {
      const VectorX q = randomVector(n, rng), qd = randomVector(n, rng), z = randomVector(n, rng),
                    zd = randomVector(n, rng);
      for (const bool same : {false, true}) {
        const VectorX& zeta = same ? qd : z;
        MatrixX Yref = MatrixX::Constant(n, N, -3e300), Y = MatrixX::Constant(n, N, 1e300);
        BaseMomentumRegressors ref(n, bp.m), mom(n, bp.m);
        ref.P1.setConstant(-1e300);
        ref.P2.setConstant(5.0);
        ref.PG.setConstant(1e300);
        mom.P1.setConstant(1e300);
        mom.P2.setConstant(-7.0);
        mom.PG.setConstant(3.0);
        mom.Pfr.setConstant(1e300);
        controlRegressor(m, rd1, bp, q, qd, zeta, zd, Yref);
        // controlRegressor computes only the selected columns: those of the full regressor, selected, and the
        // friction regressor.
        MatrixX Ysel(n, N);
        selectColumns(bp, regressor(m, rd2, q, qd, zeta, zd), Ysel);
        Ysel.rightCols(3 * n) = frictionRegressor(m, rd2, qd);
        EXPECT_TRUE(Yref == Ysel) << m.name << " same=" << same;
        baseMomentumRegressors(m, rd1, bp, q, qd, ref);
        controlAndMomentumRegressors(m, rd2, bp, q, qd, zeta, zd, Y, mom);
        EXPECT_TRUE(Y == Yref) << m.name << " same=" << same;
        EXPECT_TRUE(mom.P1 == ref.P1) << m.name;
        EXPECT_TRUE(mom.P2 == ref.P2) << m.name;
        EXPECT_TRUE(mom.PG == ref.PG) << m.name;
        EXPECT_TRUE(mom.Pfr == ref.Pfr) << m.name;
        // baseMomentumRegressors computes only the selected columns: those of the full regressors, selected.
        momentumRegressors(m, rd2, q, qd);
        MatrixX S1(n, bp.m), S2(n, bp.m), SG(n, bp.m);
        selectColumns(bp, rd2.Y1, S1);
        selectColumns(bp, rd2.Y2, S2);
        selectColumns(bp, rd2.YG, SG);
        EXPECT_TRUE(ref.P1 == S1 && ref.P2 == S2 && ref.PG == SG) << m.name;
        // The workspaces swapped: each one has just run the other kind of call, and the results are the same.
        MatrixX Y3 = MatrixX::Constant(n, N, 1e300), Y4 = MatrixX::Constant(n, N, -1e300);
        BaseMomentumRegressors mom3(n, bp.m);
        mom3.P1.setConstant(1e300);
        mom3.P2.setConstant(-7.0);
        mom3.PG.setConstant(3.0);
        controlAndMomentumRegressors(m, rd1, bp, q, qd, zeta, zd, Y3, mom3);
        controlRegressor(m, rd2, bp, q, qd, zeta, zd, Y4);
        EXPECT_TRUE(Y3 == Yref && Y4 == Yref) << m.name << " same=" << same;
        EXPECT_TRUE(mom3.P1 == ref.P1 && mom3.P2 == ref.P2 && mom3.PG == ref.PG) << m.name;
      }
    }
  }
}

TEST(Regressors, SweepAvx2IsTheEigenSweepBitForBit) {
  // The momentum family's forward sweep in AVX2 registers (sweep_avx2.cpp) against Transform::apply's Eigen
  // expressions, v_i = X_i v_{i−1} + q̇_i s_i and a^g_i = X_i a^g_{i−1}: bit for bit in the portable build, whose
  // Eigen code is unfused as the kernel is; within rounding in a build that lets the compiler fuse (the native
  // one, __FMA__). Every model of the suite, a tilted gravity, 20 states each, with and without a^g.
  if (!cpu::avx2()) GTEST_SKIP() << "no AVX2 pass here (" << cpu::variant() << ")";
  const std::vector<Model> ms = modelsAndTiltedGravity();
  std::mt19937 rng(2612);
  int compared = 0;
  for (const Model& m : ms) {
    const int n = m.dof();
    RegressorData rd(m);
    std::vector<Vec6> v(n), ag(n), v_ref(n), ag_ref(n);
    Vec6 ag0 = Vec6::Zero();
    ag0.tail<3>() = -m.gravity;
    for (int trial = 0; trial < 20; ++trial) {
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, trial < 10 ? 2.0 : 50.0);
      computeJointTransforms(m, q, rd.X_up);
      for (int i = 0; i < n; ++i) {
        v_ref[i] = (i == 0 ? Vec6::Zero() : rd.X_up[i].apply(v_ref[i - 1])) + qd[i] * rd.S[i];
        ag_ref[i] = rd.X_up[i].apply(i == 0 ? ag0 : ag_ref[i - 1]);
      }
      for (const bool gravity : {true, false}) {
        sl::momentumSweepAvx2(n, rd.X_up[0].E.data(), rd.S[0].data(), qd.data(), ag0.data(), v[0].data(),
                              gravity ? ag[0].data() : nullptr);
        for (int i = 0; i < n; ++i) {
#ifndef __FMA__
          ASSERT_TRUE(v[i] == v_ref[i]) << m.name << " body " << i << " trial " << trial;
          if (gravity) {
            ASSERT_TRUE(ag[i] == ag_ref[i]) << m.name << " body " << i << " trial " << trial;
          }
#else
          ASSERT_LE((v[i] - v_ref[i]).norm(), 1e-13 * (1.0 + v_ref[i].norm())) << m.name << " body " << i;
          if (gravity) {
            ASSERT_LE((ag[i] - ag_ref[i]).norm(), 1e-13 * (1.0 + ag_ref[i].norm())) << m.name;
          }
#endif
        }
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 40 * static_cast<int>(ms.size()));
}

TEST(Regressors, ProductsEqualTheFormedRegressors) {
  // controlProducts (the control step's Y Ŵ and Yᵀe_s without forming Y, O(n)) against controlRegressor's Y:
  // the dispatched pass (AVX2 where the CPU has it) and the portable one, on the chains, the arms, the armature
  // chain and a tilted gravity; ζ ≠ q̇ and ζ = q̇. τ is accumulated into (it starts nonzero), g starts as
  // garbage (every entry must be written). controlProductsAndMomentumRegressors gives the same bits as
  // controlProducts and as baseMomentumRegressors.
  const std::vector<Model> ms = modelsAndTiltedGravity();
  std::mt19937 rng(78);
  for (const Model& m : ms) {
    const int n = m.dof();
    const BaseParameters bp = computeBaseParameters(m);
    const int N = bp.m + 3 * n;
    RegressorData rd1(m), rd2(m);
    MatrixX Y(n, N);
    for (int trial = 0; trial < 4; ++trial) {
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0), z = randomVector(n, rng, 2.0),
                    zd = randomVector(n, rng, 4.0), y = randomVector(n, rng, 1.0), W = randomVector(N, rng, 2.0),
                    tau0 = randomVector(n, rng, 5.0);
      for (const bool same : {false, true}) {
        const VectorX& zeta = same ? qd : z;
        controlRegressor(m, rd1, bp, q, qd, zeta, zd, Y);
        // The scales of the sums (no cancellation can hide an error below them).
        const double st = (Y.cwiseAbs() * W.cwiseAbs()).maxCoeff();
        const double sg = (Y.cwiseAbs().transpose() * y.cwiseAbs()).maxCoeff();
        const VectorX tau_ref = Y * W, g_ref = Y.transpose() * y;
        VectorX tau = tau0, g = VectorX::Constant(N, 1e300), tau_p = tau0, g_p = VectorX::Constant(N, -1e300);
        controlProducts(m, rd2, bp, q, qd, zeta, zd, W, y, tau, g);
        controlProductsGeneric(m, rd2, bp, q, qd, zeta, zd, W, y, tau_p, g_p);
        EXPECT_LT((tau - tau0 - tau_ref).cwiseAbs().maxCoeff(), 1e-13 * st) << m.name << " same=" << same;
        EXPECT_LT((g - g_ref).cwiseAbs().maxCoeff(), 1e-13 * sg) << m.name << " same=" << same;
        EXPECT_LT((tau_p - tau0 - tau_ref).cwiseAbs().maxCoeff(), 1e-13 * st) << m.name << " same=" << same;
        EXPECT_LT((g_p - g_ref).cwiseAbs().maxCoeff(), 1e-13 * sg) << m.name << " same=" << same;
        BaseMomentumRegressors ref(n, bp.m), mom(n, bp.m);
        mom.P1.setConstant(1e300);
        mom.P2.setConstant(-7.0);
        mom.PG.setConstant(3.0);
        mom.Pfr.setConstant(1e300);
        baseMomentumRegressors(m, rd1, bp, q, qd, ref);
        VectorX tau2 = tau0, g2 = VectorX::Constant(N, 3e300);
        controlProductsAndMomentumRegressors(m, rd2, bp, q, qd, zeta, zd, W, y, tau2, g2, mom);
        EXPECT_TRUE(tau2 == tau && g2 == g) << m.name << " same=" << same;
        EXPECT_TRUE(mom.P1 == ref.P1 && mom.P2 == ref.P2 && mom.PG == ref.PG && mom.Pfr == ref.Pfr) << m.name;
      }
    }
  }
}

TEST(Regressors, ZerosKeptPassesAreThePublicOnesBitForBit) {
  // The learning step's passes that leave the zeros below each joint in place (zeros_kept.hpp) give the public
  // passes' bits on outputs zero-initialized once and rewritten state after state, as the filters' buffers are,
  // also with a matrix of Φ2's structure subtracted between calls (the q̇-noise mean); an entry where the
  // precondition is broken is left as it was, which the public passes overwrite.
  const std::vector<Model> ms = modelsAndTiltedGravity();
  std::mt19937 rng(79);
  for (const Model& m : ms) {
    const int n = m.dof();
    const BaseParameters bp = computeBaseParameters(m);
    const int N = bp.m + 3 * n;
    RegressorData rd1(m), rd2(m);
    BaseMomentumRegressors pub(n, bp.m), kept(n, bp.m), pub2(n, bp.m), kept2(n, bp.m), mean(n, bp.m);
    MatrixX Ypub = MatrixX::Zero(n, N), Ykept = MatrixX::Zero(n, N), Gpub = MatrixX::Zero(n, N),
            Gkept = MatrixX::Zero(n, N);
    for (int trial = 0; trial < 6; ++trial) {
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0), z = randomVector(n, rng, 2.0),
                    zd = randomVector(n, rng, 4.0), y = randomVector(n, rng, 1.0), W = randomVector(N, rng, 2.0),
                    tau0 = randomVector(n, rng, 5.0);
      baseMomentumRegressors(m, rd1, bp, q, qd, pub);
      zeros_kept::baseMomentumRegressors(m, rd2, bp, q, qd, kept);
      EXPECT_TRUE(test::bitEqual(pub.P1, kept.P1) && test::bitEqual(pub.P2, kept.P2) &&
                  test::bitEqual(pub.PG, kept.PG) && test::bitEqual(pub.Pfr, kept.Pfr))
          << m.name << " trial " << trial;
      for (const bool same : {false, true}) {
        const VectorX& zeta = same ? qd : z;
        controlRegressor(m, rd1, bp, q, qd, zeta, zd, Ypub);
        zeros_kept::controlRegressor(m, rd2, bp, q, qd, zeta, zd, Ykept);
        EXPECT_TRUE(test::bitEqual(Ypub, Ykept)) << m.name << " same=" << same;
        controlRegressorGivenTransforms(m, rd1, bp, qd, zeta, zd, Gpub);  // rd's transforms of q, from above
        zeros_kept::controlRegressorGivenTransforms(m, rd2, bp, qd, zeta, zd, Gkept);
        EXPECT_TRUE(test::bitEqual(Gpub, Gkept)) << m.name << " same=" << same;
        VectorX tau1 = tau0, tau2 = tau0, g1 = VectorX::Constant(N, 1e300), g2 = VectorX::Constant(N, -1e300);
        controlProductsAndMomentumRegressors(m, rd1, bp, q, qd, zeta, zd, W, y, tau1, g1, pub2);
        zeros_kept::controlProductsAndMomentumRegressors(m, rd2, bp, q, qd, zeta, zd, W, y, tau2, g2, kept2);
        EXPECT_TRUE(test::bitEqual(tau1, tau2) && test::bitEqual(g1, g2)) << m.name << " same=" << same;
        EXPECT_TRUE(test::bitEqual(pub2.P1, kept2.P1) && test::bitEqual(pub2.P2, kept2.P2) &&
                    test::bitEqual(pub2.PG, kept2.PG) && test::bitEqual(pub2.Pfr, kept2.Pfr))
            << m.name << " same=" << same;
      }
      // Φ2's structure subtracted, as the q̇-noise mean is: the zeros stay +0 for the next pass.
      baseMomentumRegressors(m, rd1, bp, randomVector(n, rng, 3.0), randomVector(n, rng, 2.0), mean);
      kept.P2 -= 0.01 * mean.P2;
      kept2.P2 -= 0.01 * mean.P2;
    }
    // A broken precondition: the entry is not written by the zeros-kept pass, and is by the public one.
    if (n >= 2 && bp.selected[0] < 10) {  // a column of body 0, with rows 1 … n − 1 below its joint
      kept.P1(n - 1, 0) = 42.0;
      pub.P1(n - 1, 0) = 42.0;
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0);
      zeros_kept::baseMomentumRegressors(m, rd2, bp, q, qd, kept);
      baseMomentumRegressors(m, rd1, bp, q, qd, pub);
      EXPECT_EQ(kept.P1(n - 1, 0), 42.0) << m.name;
      EXPECT_EQ(pub.P1(n - 1, 0), 0.0) << m.name;
    }
  }
}
