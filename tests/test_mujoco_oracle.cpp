// Oracle: MuJoCo 2.2.2 on the MJCF written by rclrc::toMjcf. Checks the exporter (geometry, inertials,
// gravity, no passive forces or constraints) and rclrc's inverse dynamics and CRBA against an independent
// engine.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"
#include "rclrc/simulation/mujoco_plant.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using rclrc::test::randomChain;
using rclrc::test::randomVector;
using rclrc::test::relErr;

namespace {

constexpr double kTol = 1e-9;

std::vector<Model> models() {
  std::vector<Model> ms{Model::panda()};
  for (unsigned seed : {41u, 42u, 43u})
    for (int n : {1, 2, 4, 6, 7, 10, 12})
      ms.push_back(randomChain(n, seed * 100u + static_cast<unsigned>(n), true));
  std::mt19937 rng(8);
  for (int n : {3, 7}) {
    Model m = randomChain(n, 900u + static_cast<unsigned>(n), true);
    for (Joint& j : m.joints) j.axis = randomVector(3, rng).normalized();  // general hinge/slide axes
    ms.push_back(m);
  }
  for (const char* arm : {"ur5e", "iiwa14", "gen3"}) ms.push_back(Model::fromName(arm));  // iiwa: armature
  Model rotor = randomChain(6, 950u, true);  // armature on a random chain with prismatic joints
  rotor.armature = randomVector(6, rng).cwiseAbs();
  ms.push_back(rotor);
  return ms;
}

Eigen::Matrix4d pose(const mjtNum* xpos, const mjtNum* xmat) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(xmat);
  T.topRightCorner<3, 1>() = Eigen::Map<const Vec3>(xpos);
  return T;
}

struct MaxErr {
  std::map<std::string, double> e;
  void add(const std::string& k, double v) { e[k] = std::max(e[k], v); }
  ~MaxErr() {
    for (const auto& [k, v] : e) std::printf("[mujoco oracle] max rel err %-14s %.3e\n", k.c_str(), v);
  }
};

}  // namespace

TEST(MujocoOracle, InverseDynamicsMassMatrixAndKinematicsAgree) {
  MaxErr worst;
  std::mt19937 rng(99);
  int index = 0;
  for (const Model& model : models()) {
    SCOPED_TRACE("model #" + std::to_string(index++) + " " + model.name);
    const int n = model.dof();
    const MjModelPtr m = compileMjcf(toMjcf(model));
    ASSERT_EQ(m->nq, n);
    ASSERT_EQ(m->nv, n);
    ASSERT_EQ(m->nbody, n + 1);
    ASSERT_EQ(m->nsite, 1);
    // The exporter adds nothing that would change the dynamics.
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(m->dof_armature[i], model.armature[i]);
      EXPECT_EQ(m->dof_damping[i], 0.0);
      EXPECT_EQ(m->jnt_limited[i], 0);
    }
    EXPECT_EQ(m->ngeom, 0);
    const MjDataPtr dm(mj_makeData(m.get()));
    Data d(model);
    MatrixX M_mj(n, n);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M_row(n, n);
    VectorX res(n);
    for (int trial = 0; trial < 8; ++trial) {
      SCOPED_TRACE("trial " + std::to_string(trial));
      const VectorX q = randomVector(n, rng, 2.5), qd = randomVector(n, rng, 2.0),
                    qdd = randomVector(n, rng, 3.0);
      Eigen::Map<VectorX>(dm->qpos, n) = q;
      Eigen::Map<VectorX>(dm->qvel, n) = qd;
      Eigen::Map<VectorX>(dm->qacc, n) = qdd;
      mj_inverse(m.get(), dm.get());
      ASSERT_EQ(dm->nefc, 0);

      forwardKinematics(model, d, q);
      const VectorX tau = rnea(model, d, q, qd, qd, qdd);
      double err = relErr(Eigen::Map<const VectorX>(dm->qfrc_inverse, n), tau);
      worst.add("qfrc_inverse", err);
      EXPECT_LE(err, kTol);

      mj_rne(m.get(), dm.get(), 1, res.data());  // bodies only: MuJoCo adds armature in mj_inverse
      err = relErr(VectorX(res + model.armature.cwiseProduct(qdd)), tau);
      worst.add("mj_rne_acc", err);
      EXPECT_LE(err, kTol);
      // Bias only: C q̇ + G.
      mj_rne(m.get(), dm.get(), 0, res.data());
      err = relErr(res, VectorX(rnea(model, d, q, qd, qd, VectorX::Zero(n))));
      worst.add("mj_rne_bias", err);
      EXPECT_LE(err, kTol);

      mj_fullM(m.get(), M_row.data(), dm->qM);
      M_mj = M_row;
      err = relErr(M_mj, crba(model, d, q));
      worst.add("mass", err);
      EXPECT_LE(err, kTol);

      // Body i's frame after its joint is rclrc frame i; the site is the flange.
      forwardKinematics(model, d, q);
      for (int i = 1; i <= n; ++i) {
        err = relErr(pose(dm->xpos + 3 * i, dm->xmat + 9 * i), framePose(d, i));
        worst.add("body_pose", err);
        EXPECT_LE(err, kTol) << "body " << i;
      }
      err = relErr(pose(dm->site_xpos, dm->site_xmat), flangePose(d));
      worst.add("flange_pose", err);
      EXPECT_LE(err, kTol);
    }
  }
}

// The exported text itself: full precision, gravity, no contacts, and the inertial frame round trip.
TEST(MujocoOracle, ExportedInertialsReproduceTheLinkParameters) {
  const Model model = randomChain(5, 7u, true);
  const std::string xml = toMjcf(model);
  EXPECT_NE(xml.find("contact=\"disable\""), std::string::npos);
  EXPECT_NE(xml.find("gravity=\"0 0 -9.8100000000000005\""), std::string::npos) << xml;
  const MjModelPtr m = compileMjcf(xml);
  for (int i = 0; i < model.dof(); ++i) {
    const RigidBodyInertia b = RigidBodyInertia::fromParameters(model.joints[i].W);
    const int body = i + 1;
    EXPECT_NEAR(m->body_mass[body], b.mass, 1e-14);
    const Eigen::Quaterniond iq(m->body_iquat[4 * body], m->body_iquat[4 * body + 1],
                                m->body_iquat[4 * body + 2], m->body_iquat[4 * body + 3]);
    const Mat3 R = iq.normalized().toRotationMatrix();
    const Vec3 diag = Eigen::Map<const Vec3>(m->body_inertia + 3 * body);
    const Mat3 Jc = R * diag.asDiagonal() * R.transpose();
    EXPECT_LE(relErr(Jc, b.inertia_com), 1e-13) << "link " << i;
    EXPECT_LE(relErr(Eigen::Map<const Vec3>(m->body_ipos + 3 * body), b.com), 1e-14) << "link " << i;
    EXPECT_TRUE(diag.minCoeff() > 0.0);
  }
}
