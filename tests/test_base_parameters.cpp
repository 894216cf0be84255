// Base parameters: RPNA and Gautier's QR agree, regressors annihilate the nullspace, Panda has m = 43.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/regressors/regressors.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using rclrc::test::randomChain;
using rclrc::test::randomVector;

namespace {

int numericalRank(const MatrixX& A, double tol = 1e-9) {
  Eigen::JacobiSVD<MatrixX> svd(A);
  const auto& s = svd.singularValues();
  int r = 0;
  while (r < s.size() && s[r] > tol * s[0]) ++r;
  return r;
}

/// Stacked Φ(q, q̇, q̇, q̈) over random samples (the numerical identifiability reference).
MatrixX stackedRegressor(const Model& m, int samples, unsigned seed) {
  RegressorData rd(m);
  const int n = m.dof();
  std::mt19937 rng(seed);
  MatrixX A(samples * n, m.numInertialParameters());
  for (int k = 0; k < samples; ++k) {
    const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0), qdd = randomVector(n, rng, 5.0);
    A.middleRows(k * n, n) = regressor(m, rd, q, qd, qd, qdd);
  }
  return A;
}

void checkAnnihilation(const Model& m, const BaseParameters& bp, unsigned seed, double tol = 1e-9) {
  RegressorData rd(m);
  const int n = m.dof();
  std::mt19937 rng(seed);
  const MatrixX PmPp = bp.P_m * bp.P_p;
  for (int k = 0; k < 4; ++k) {
    const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0);
    const VectorX z = randomVector(n, rng, 2.0), zd = randomVector(n, rng, 4.0);
    const MatrixX Y = regressor(m, rd, q, qd, z, zd);
    EXPECT_LT((Y * PmPp - Y).cwiseAbs().maxCoeff(), tol * std::max(1.0, Y.cwiseAbs().maxCoeff())) << m.name;
    momentumRegressors(m, rd, q, qd);
    for (const MatrixX* P : {&rd.Y1, &rd.Y2, &rd.YG})
      EXPECT_LT((*P * PmPp - *P).cwiseAbs().maxCoeff(), tol * std::max(1.0, P->cwiseAbs().maxCoeff())) << m.name;
  }
}

}  // namespace

TEST(BaseParameters, PandaHas43AndRpnaKeepsKhalilSet) {
  const Model m = Model::panda();
  const BaseParameters bp = computeBaseParameters(m, BaseParameterMethod::Rpna);
  EXPECT_EQ(bp.m, 43);
  EXPECT_EQ(bp.m + 3 * m.dof(), 64);
  // Link 1 keeps {Jzz}; links 2–7 keep {mcx, mcy, Jxx, Jzz, Jxy, Jxz, Jyz} (NOTES §4).
  std::vector<int> expect{6};
  for (int i = 1; i < 7; ++i)
    for (int l : {kMCx, kMCy, kJxx, kJzz, kJxy, kJxz, kJyz}) expect.push_back(10 * i + l);
  EXPECT_EQ(bp.selected, expect);
  EXPECT_LT((bp.P_p * bp.P_m - MatrixX::Identity(43, 43)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((bp.P_p * bp.Z).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(bp.names.size(), 43u);
  EXPECT_EQ(bp.names[0], "J1zz + J2yy");
  checkAnnihilation(m, bp, 5);
  EXPECT_EQ(numericalRank(stackedRegressor(m, 60, 3)), 43);
}

TEST(BaseParameters, RpnaAndQrSpanTheSameSpaceOnRandomChains) {
  unsigned seed = 300;
  for (int n : {1, 2, 3, 5, 7, 9, 12}) {
    for (bool prismatic : {false, true}) {
      const Model m = randomChain(n, seed++, prismatic);
      const BaseParameters a = computeBaseParameters(m, BaseParameterMethod::Rpna);
      const BaseParameters b = computeBaseParameters(m, BaseParameterMethod::Qr);
      const int rank = numericalRank(stackedRegressor(m, std::max(60, 10 * n), seed + 1000));
      EXPECT_EQ(a.m, rank) << m.name << " prismatic=" << prismatic;
      EXPECT_EQ(b.m, rank) << m.name;
      // Same nullspace: [Z_a Z_b] has rank 10n − m.
      MatrixX ZZ(10 * n, a.Z.cols() + b.Z.cols());
      ZZ << a.Z, b.Z;
      EXPECT_EQ(numericalRank(ZZ), 10 * n - a.m) << m.name;
      checkAnnihilation(m, a, seed);
      checkAnnihilation(m, b, seed);
      // Base parameter values agree: both maps give the same regressor output.
      const VectorX W = m.linkParameters();
      RegressorData rd(m);
      std::mt19937 rng(seed);
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0), qdd = randomVector(n, rng);
      const MatrixX Y = regressor(m, rd, q, qd, qd, qdd);
      MatrixX Ya(n, a.m), Yb(n, b.m);
      selectColumns(a, Y, Ya);
      selectColumns(b, Y, Yb);
      EXPECT_LT((Ya * a.project(W) - Y * W).cwiseAbs().maxCoeff(), 1e-9) << m.name;
      EXPECT_LT((Yb * b.project(W) - Y * W).cwiseAbs().maxCoeff(), 1e-9) << m.name;
    }
  }
}

TEST(BaseParameters, SpecialGeometry) {
  // Parallel axes (planar arm, all alpha = 0) with vertical axes: gravity does not enter.
  Model m = randomChain(4, 77);
  for (auto& j : m.joints) j.X_tree = Transform::fromPose(Mat3::Identity(), Vec3(0.3, 0.0, 0.05));
  const BaseParameters a = computeBaseParameters(m, BaseParameterMethod::Rpna);
  const BaseParameters b = computeBaseParameters(m, BaseParameterMethod::Qr);
  EXPECT_EQ(a.m, b.m);
  EXPECT_EQ(a.m, numericalRank(stackedRegressor(m, 60, 4)));
  checkAnnihilation(m, a, 8);
  // First axis horizontal (not parallel to gravity).
  Model h = randomChain(5, 78);
  h.joints[0].X_tree = Transform::fromPose(rotX(1.5707963267948966), Vec3(0, 0, 0.2));
  const BaseParameters c = computeBaseParameters(h, BaseParameterMethod::Rpna);
  EXPECT_EQ(c.m, numericalRank(stackedRegressor(h, 80, 5)));
  checkAnnihilation(h, c, 9);
}

TEST(BaseParameters, ControlRegressorIsBaseAndFrictionBlocks) {
  // [Φ P_m, Φ_fric] [P_p W; f_v; f_c; f_o] = M ζ̇ + C ζ + G + F(q̇), with the Coulomb shape of the model.
  for (Model m : {Model::panda(), randomChain(6, 55, true)}) {
    m.friction.smoothing.setConstant(0.02);
    const BaseParameters bp = computeBaseParameters(m);
    const int n = m.dof(), N = bp.m + 3 * n;
    RegressorData rd(m);
    Data d(m);
    VectorX W(N);
    W << bp.project(m.linkParameters()), m.frictionParameters();
    MatrixX Y(n, N);
    std::mt19937 rng(4);
    for (int k = 0; k < 4; ++k) {
      const VectorX q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 2.0);
      const VectorX z = randomVector(n, rng, 2.0), zd = randomVector(n, rng, 4.0);
      controlRegressor(m, rd, bp, q, qd, z, zd, Y);
      const VectorX expect = rnea(m, d, q, qd, z, zd) + frictionTorque(m, d, qd);
      EXPECT_LT(rclrc::test::relErr(VectorX(Y * W), expect), 1e-12) << m.name;
    }
  }
}

// The rank tolerance regroups near-dependences: a chain whose joint angles (a roll and a yaw of every joint's
// tree transform) are perturbed by ±1e-5 rad has the base parameters of the exact chain, up to O(1e-5) in the
// identities, while a tight tolerance (1e-9) counts the perturbed columns as independent.
TEST(BaseParameters, ToleranceRegroupsNearDependences) {
  std::mt19937 rng(12);
  unsigned seed = 60;
  for (const Model& exact : {Model::panda(), Model::fromName("ur5e"), Model::fromName("iiwa14")}) {
    ++seed;
    Model bent = exact;
    for (Joint& j : bent.joints) {
      const double da = (rng() % 2 ? 1e-5 : -1e-5), dz = (rng() % 2 ? 1e-5 : -1e-5);
      j.X_tree = Transform::fromPose(rotX(da) * j.X_tree.rotation() * rotZ(dz), j.X_tree.translation());
    }
    const int m = computeBaseParameters(exact).m;
    SCOPED_TRACE("seed " + std::to_string(seed) + ", exact m = " + std::to_string(m));
    const BaseParameters a = computeBaseParameters(bent, BaseParameterMethod::Rpna);
    const BaseParameters b = computeBaseParameters(bent, BaseParameterMethod::Qr);
    EXPECT_EQ(a.m, m);
    EXPECT_EQ(b.m, m);
    EXPECT_EQ(numericalRank(stackedRegressor(bent, 70, seed), kBaseParameterTolerance), m);
    EXPECT_GT(computeBaseParameters(bent, BaseParameterMethod::Rpna, 0, 1, 1e-9).m, m);
    EXPECT_GT(numericalRank(stackedRegressor(bent, 70, seed), 1e-9), m);
    checkAnnihilation(bent, a, seed, 1e-4);
    checkAnnihilation(bent, b, seed, 1e-4);
  }
}

// Built-in arms: the counts of the exact geometry (7n - 6 for the 7-DoF arms and the UR5e's 36, NOTES §4; the
// iiwa's armature adds 5), also for the Gen3 whose rounded rolls leave two near-dependent columns; a clear gap around the cut.
TEST(BaseParameters, BuiltinArmsCountsAndGap) {
  for (auto [name, expect] : {std::pair{"ur5e", 36}, {"iiwa14", 43 + 5}, {"gen3", 43}}) {
    SCOPED_TRACE(name);
    const Model m = Model::fromName(name);
    const BaseParameters a = computeBaseParameters(m, BaseParameterMethod::Rpna);
    EXPECT_EQ(a.m, expect);
    EXPECT_EQ(computeBaseParameters(m, BaseParameterMethod::Qr).m, expect);
    const VectorX sv = stackedRegressorSingularValues(m);
    EXPECT_GT(sv[expect - 1] / sv[0], 1e-2);
    EXPECT_LT(sv[expect] / sv[0], 1e-5);
    checkAnnihilation(m, a, 3, 1e-4);
  }
}

// Armature: one more column per joint, kept where identifiable and regrouped otherwise (joint 1's with link 1's
// inertia about the fixed first axis); counts equal the stacked rank, regressors annihilate Z, and a model
// without armature keeps its columns and count (Panda: 43, N = 64).
TEST(BaseParameters, ArmatureColumnsKeptOrRegrouped) {
  Model zero = Model::fromName("iiwa14");
  zero.armature.setZero();
  const int m0 = computeBaseParameters(zero).m;
  for (Model m : {Model::fromName("iiwa14"), randomChain(6, 140, true), randomChain(5, 141, false)}) {
    SCOPED_TRACE(m.name);
    if (!m.hasArmature()) m.armature = VectorX::Constant(m.dof(), 0.25);
    const int n = m.dof();
    const BaseParameters a = computeBaseParameters(m, BaseParameterMethod::Rpna);
    const BaseParameters b = computeBaseParameters(m, BaseParameterMethod::Qr);
    const int rank = numericalRank(stackedRegressor(m, std::max(60, 10 * n), 7), kBaseParameterTolerance);
    EXPECT_EQ(a.m, rank);
    EXPECT_EQ(b.m, rank);
    EXPECT_EQ(a.P_m.rows(), 11 * n);
    checkAnnihilation(m, a, 21);
    checkAnnihilation(m, b, 21);
    Model none = m;
    none.armature.setZero();
    EXPECT_GT(a.m, computeBaseParameters(none).m);
    EXPECT_LE(a.m, computeBaseParameters(none).m + n);
    // W_base reproduces the torque with the armature.
    RegressorData rd(m);
    Data d(m);
    std::mt19937 rng(5);
    const VectorX q = randomVector(n, rng, 2.0), qd = randomVector(n, rng), zd = randomVector(n, rng, 3.0);
    MatrixX Yb(n, a.m);
    selectColumns(a, regressor(m, rd, q, qd, qd, zd), Yb);
    EXPECT_LT((Yb * a.project(m.inertialParameters()) - rnea(m, d, q, qd, qd, zd)).cwiseAbs().maxCoeff(), 1e-9);
  }
  // iiwa (vertical first axis, second axis through it): I_a,1 regroups with J1zz, I_a,2 with J2zz; the other
  // five are identifiable.
  const BaseParameters iiwa = computeBaseParameters(Model::fromName("iiwa14"));
  EXPECT_EQ(iiwa.m, m0 + 5);
  EXPECT_EQ(std::count_if(iiwa.selected.begin(), iiwa.selected.end(), [](int c) { return c >= 70; }), 5);
  EXPECT_EQ(iiwa.names[0], "J1zz + J2yy + Ia1");
  EXPECT_EQ(computeBaseParameters(Model::panda()).P_m.rows(), 70);
}
