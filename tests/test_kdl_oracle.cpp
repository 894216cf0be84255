// Oracle: Orocos KDL 1.5, an independent implementation of RNE, mass matrix, Coriolis, gravity, FK and the
// Jacobian. The KDL chain is built here from the rclrc Model: per joint a fixed segment carrying X_tree, then
// a RotAxis/TransAxis segment whose tip is frame i and which carries the link inertia; a last fixed segment
// is the flange.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <map>
#include <string>

#include <Eigen/SVD>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using rclrc::test::randomChain;
using rclrc::test::randomVector;
using rclrc::test::relErr;

namespace {

constexpr double kTol = 1e-10;

KDL::Vector toKdl(const Vec3& v) {
  return KDL::Vector(v.x(), v.y(), v.z());
}

KDL::Frame toKdl(const Transform& X) {
  const Mat3 R = X.rotation();  // pose of the child frame in the parent
  return KDL::Frame(
      KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
      toKdl(X.translation()));
}

KDL::Chain toKdlChain(const Model& m) {
  KDL::Chain chain;
  for (int i = 0; i < m.dof(); ++i) {
    const Joint& j = m.joints[i];
    chain.addSegment(KDL::Segment(j.name + "_tree", KDL::Joint(KDL::Joint::None), toKdl(j.X_tree)));
    const KDL::Joint kj(j.name, KDL::Vector::Zero(), toKdl(j.axis),
                        j.type == JointType::Revolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis);
    // KDL::RigidBodyInertia(m, c, I_c): mass, CoM in the segment tip frame, rotational inertia ABOUT THE CoM.
    const RigidBodyInertia b = RigidBodyInertia::fromParameters(j.W);
    const Mat3& Jc = b.inertia_com;
    const KDL::RigidBodyInertia I(
        b.mass, toKdl(b.com),
        KDL::RotationalInertia(Jc(0, 0), Jc(1, 1), Jc(2, 2), Jc(0, 1), Jc(0, 2), Jc(1, 2)));
    chain.addSegment(KDL::Segment(m.link_names[i], kj, KDL::Frame::Identity(), I));
  }
  chain.addSegment(KDL::Segment("flange", KDL::Joint(KDL::Joint::None), toKdl(m.X_flange)));
  return chain;
}

KDL::JntArray toKdl(const VectorX& v) {
  KDL::JntArray a(static_cast<unsigned>(v.size()));
  a.data = v;
  return a;
}

Eigen::Matrix4d toMatrix(const KDL::Frame& F) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T(r, c) = F.M(r, c);
    T(r, 3) = F.p(r);
  }
  return T;
}

/// Test models: Panda, random DH chains with prismatic joints, and random chains with general (non-z) axes.
std::vector<Model> models() {
  std::vector<Model> ms{Model::panda()};
  for (unsigned seed : {101u, 202u, 303u})
    for (int n : {1, 2, 3, 5, 7, 9, 12}) ms.push_back(randomChain(n, seed + static_cast<unsigned>(n), true));
  std::mt19937 rng(77);
  for (int n : {3, 6, 12}) {
    Model m = randomChain(n, 500u + static_cast<unsigned>(n), true);
    for (Joint& j : m.joints) j.axis = randomVector(3, rng).normalized();
    ms.push_back(m);
  }
  for (const char* arm : {"ur5e", "iiwa14", "gen3"}) {  // built-in arms; KDL has no rotor inertia
    Model m = Model::fromName(arm);
    m.armature.setZero();
    ms.push_back(m);
  }
  return ms;
}

struct MaxErr {
  std::map<std::string, double> e;
  void add(const std::string& k, double v) { e[k] = std::max(e[k], v); }
  ~MaxErr() {
    for (const auto& [k, v] : e) std::printf("[kdl oracle] max rel err %-12s %.3e\n", k.c_str(), v);
  }
};

}  // namespace

TEST(KdlOracle, DynamicsKinematicsAndJacobianAgree) {
  MaxErr worst;
  std::mt19937 rng(2024);
  int checked_models = 0;
  for (const Model& m : models()) {
    const int n = m.dof();
    const KDL::Chain chain = toKdlChain(m);
    ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), n);
    KDL::ChainIdSolver_RNE rne(chain, toKdl(m.gravity));
    KDL::ChainDynParam dyn(chain, toKdl(m.gravity));
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac_solver(chain);
    KDL::ChainJntToJacDotSolver jacdot_solver(chain);  // default: hybrid (base frame, end-effector point)
    Data d(m);
    for (int trial = 0; trial < 8; ++trial) {
      const VectorX q = randomVector(n, rng, 2.5), qd = randomVector(n, rng, 2.0),
                    qdd = randomVector(n, rng, 3.0);
      const KDL::JntArray kq = toKdl(q), kqd = toKdl(qd), kqdd = toKdl(qdd);
      SCOPED_TRACE("model #" + std::to_string(checked_models) + " " + m.name + " trial " +
                   std::to_string(trial));

      // RNE torques (no friction: rnea with zeta = qd).
      KDL::JntArray tau(static_cast<unsigned>(n));
      const KDL::Wrenches f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero());
      ASSERT_GE(rne.CartToJnt(kq, kqd, kqdd, f_ext, tau), 0);
      forwardKinematics(m, d, q);
      const VectorX tau_r = rnea(m, d, q, qd, qd, qdd);
      double err = relErr(tau_r, tau.data);
      worst.add("rne", err);
      EXPECT_LE(err, kTol);

      KDL::JntSpaceInertiaMatrix H(static_cast<unsigned>(n));
      ASSERT_GE(dyn.JntToMass(kq, H), 0);
      err = relErr(crba(m, d, q), H.data);
      worst.add("mass", err);
      EXPECT_LE(err, kTol);

      KDL::JntArray cor(static_cast<unsigned>(n)), grav(static_cast<unsigned>(n));
      ASSERT_GE(dyn.JntToCoriolis(kq, kqd, cor), 0);
      const VectorX Cqd = coriolisMatrix(m, d, q, qd) * qd;
      err = relErr(Cqd, cor.data);
      worst.add("coriolis", err);
      EXPECT_LE(err, kTol);

      ASSERT_GE(dyn.JntToGravity(kq, grav), 0);
      err = relErr(gravityTorque(m, d, q), grav.data);
      worst.add("gravity", err);
      EXPECT_LE(err, kTol);

      // Forward kinematics: frame i is the tip of KDL segment 2i; the flange is the tip of the whole chain.
      forwardKinematics(m, d, q);
      for (int i = 1; i <= n; ++i) {
        KDL::Frame F;
        ASSERT_GE(fk.JntToCart(kq, F, 2 * i), 0);
        err = relErr(framePose(d, i), toMatrix(F));
        worst.add("fk_frames", err);
        EXPECT_LE(err, kTol) << "frame " << i;
      }
      KDL::Frame F;
      ASSERT_GE(fk.JntToCart(kq, F), 0);
      err = relErr(flangePose(d), toMatrix(F));
      worst.add("fk_flange", err);
      EXPECT_LE(err, kTol);

      // Jacobian: KDL columns are twists [linear; angular] at the end-effector point in base axes;
      // rclrc's data.J is [angular; linear] at the flange origin in frame 0.
      KDL::Jacobian J(static_cast<unsigned>(n));
      ASSERT_GE(jac_solver.JntToJac(kq, J), 0);
      flangeJacobian(m, d, q, qd);
      Eigen::Matrix<double, 6, Eigen::Dynamic> Jk(6, n);
      Jk.topRows<3>() = J.data.bottomRows<3>();
      Jk.bottomRows<3>() = J.data.topRows<3>();
      err = relErr(d.J, Jk);
      worst.add("jacobian", err);
      EXPECT_LE(err, kTol);

      // J̇ q̇ in the same (hybrid) representation.
      KDL::Twist jdqd;
      ASSERT_GE(jacdot_solver.JntToJacDot(KDL::JntArrayVel(kq, kqd), jdqd), 0);
      Vec6 jdqd_k;
      jdqd_k << jdqd.rot.x(), jdqd.rot.y(), jdqd.rot.z(), jdqd.vel.x(), jdqd.vel.y(), jdqd.vel.z();
      err = relErr(d.Jdot_qd, jdqd_k);
      worst.add("jdot_qd", err);
      EXPECT_LE(err, kTol);
    }
    ++checked_models;
  }
  EXPECT_EQ(checked_models, 1 + 21 + 3 + 3);
}

// Negative control: the comparison is sensitive (a small change of one parameter or of the tree is seen), and
// the random set really contains prismatic joints and non-z axes.
TEST(KdlOracle, DetectsPerturbedModelAndCoversPrismatic) {
  int prismatic = 0, general_axis = 0;
  for (const Model& m : models())
    for (const Joint& j : m.joints) {
      prismatic += j.type == JointType::Prismatic;
      general_axis += j.axis != Vec3::UnitZ();
    }
  EXPECT_GE(prismatic, 10);
  EXPECT_GE(general_axis, 10);

  const Model m = randomChain(6, 9u, true);
  std::mt19937 rng(5);
  const VectorX q = randomVector(6, rng, 2.0), qd = randomVector(6, rng), qdd = randomVector(6, rng);
  Data d(m);
  forwardKinematics(m, d, q);
  const VectorX tau = rnea(m, d, q, qd, qd, qdd);
  for (int variant = 0; variant < 3; ++variant) {
    Model p = m;
    if (variant == 0) p.joints[2].W[kMCy] += 1e-4;
    if (variant == 1) p.joints[4].W[kJxz] += 1e-4;
    if (variant == 2) p.joints[1].X_tree.r.x() += 1e-4;
    const KDL::Chain chain = toKdlChain(p);
    KDL::ChainIdSolver_RNE rne(chain, toKdl(p.gravity));
    KDL::JntArray t(6);
    ASSERT_GE(rne.CartToJnt(toKdl(q), toKdl(qd), toKdl(qdd), KDL::Wrenches(chain.getNrOfSegments()), t), 0);
    EXPECT_GT(relErr(tau, t.data), 1e-7) << "variant " << variant;
  }
}

// The number of base parameters equals the numerical rank (relative tolerance kBaseParameterTolerance) of a
// regressor stacked from KDL alone: RNE is linear
// in the standard parameters, so column c is τ_KDL(W_ref + e_c) − τ_KDL(W_ref) with W_ref = unit masses (every
// body stays well defined for KDL).
TEST(KdlOracle, BaseParameterCountEqualsRankOfStackedKdlRegressor) {
  std::vector<Model> ms;
  unsigned seed = 900;
  for (int n : {2, 3, 5, 7}) {
    ms.push_back(randomChain(n, seed++, false));
    ms.push_back(randomChain(n, seed++, true));
  }
  Model planar = randomChain(4, 77);  // parallel vertical axes: gravity does not enter
  for (auto& j : planar.joints) j.X_tree = Transform::fromPose(Mat3::Identity(), Vec3(0.3, 0.0, 0.05));
  ms.push_back(planar);
  Model horizontal = randomChain(5, 78);  // first axis not parallel to gravity
  horizontal.joints[0].X_tree = Transform::fromPose(rotX(1.5707963267948966), Vec3(0, 0, 0.2));
  ms.push_back(horizontal);
  ms.push_back(Model::panda());
  for (const char* arm : {"ur5e", "iiwa14", "gen3"}) {  // Gen3: rounded rolls, near-dependences regrouped
    Model m = Model::fromName(arm);
    m.armature.setZero();
    ms.push_back(m);
  }
  std::mt19937 rng(31);
  for (const Model& m : ms) {
    const int n = m.dof(), P = 10 * n, samples = std::max(60, 10 * n);
    VectorX W_ref = VectorX::Zero(P);
    for (int i = 0; i < n; ++i) W_ref[10 * i + kM] = 1.0;
    std::vector<KDL::Chain> chains;  // chain with W_ref + e_c for c = 0..P-1, then W_ref
    for (int c = 0; c <= P; ++c) {
      Model mc = m;
      VectorX W = W_ref;
      if (c < P) W[c] += 1.0;
      mc.setLinkParameters(W);
      chains.push_back(toKdlChain(mc));
    }
    std::vector<KDL::ChainIdSolver_RNE> solvers;
    for (const auto& ch : chains) solvers.emplace_back(ch, toKdl(m.gravity));
    MatrixX A(samples * n, P);
    const KDL::Wrenches f_ext(chains[0].getNrOfSegments(), KDL::Wrench::Zero());
    KDL::JntArray tau(static_cast<unsigned>(n)), tau_ref(static_cast<unsigned>(n));
    for (int k = 0; k < samples; ++k) {
      const KDL::JntArray q = toKdl(randomVector(n, rng, 3.0)), qd = toKdl(randomVector(n, rng, 2.0)),
                          qdd = toKdl(randomVector(n, rng, 5.0));
      ASSERT_GE(solvers[P].CartToJnt(q, qd, qdd, f_ext, tau_ref), 0);
      for (int c = 0; c < P; ++c) {
        ASSERT_GE(solvers[c].CartToJnt(q, qd, qdd, f_ext, tau), 0);
        A.block(k * n, c, n, 1) = tau.data - tau_ref.data;
      }
    }
    Eigen::JacobiSVD<MatrixX> svd(A);
    const auto& sv = svd.singularValues();
    int rank = 0;
    while (rank < sv.size() && sv[rank] > kBaseParameterTolerance * sv[0]) ++rank;
    EXPECT_EQ(computeBaseParameters(m, BaseParameterMethod::Rpna).m, rank) << m.name;
    EXPECT_EQ(computeBaseParameters(m, BaseParameterMethod::Qr).m, rank) << m.name;
  }
}
