// URDF loader: the Panda URDF against the built-in DH model, a general chain against a hand-built Model, and
// every error path with its message. Reference inertias are merged with 6x6 spatial matrices (X^T I X), not
// with the RigidBodyInertia helpers the loader uses.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using rclrc::test::randomVector;
using rclrc::test::relErr;

namespace {

const std::string kPandaUrdf = std::string(RCLRC_SOURCE_DIR) + "/tests/data/panda.urdf";
constexpr double kHalfPi = 1.5707963267948966;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Mat3 rpy(double r, double p, double y) {
  return rotZ(y) * rotY(p) * rotX(r);
}

/// W from a 6x6 spatial inertia [J_o, h^; -h^, m I].
Vec10 paramsOf(const Mat6& I) {
  const Mat3 J = I.topLeftCorner<3, 3>(), H = I.topRightCorner<3, 3>();
  Vec10 W;
  W << I(3, 3), H(2, 1), H(0, 2), H(1, 0), J(0, 0), J(1, 1), J(2, 2), J(0, 1), J(0, 2), J(1, 2);
  return W;
}

/// Spatial inertia about the origin of a frame of a body with CoM c and inertia about the CoM R Ic R^T.
Mat6 bodyInertia(double m, const Vec3& c, const Mat3& R, const Mat3& Ic) {
  const Mat3 Jc = R * Ic * R.transpose();
  Mat6 I;
  I << Jc + m * skew(c) * skew(c).transpose(), m * skew(c), -m * skew(c), m * Mat3::Identity();
  return I;
}

/// Spatial inertia I_B (in frame B) seen in frame A, B posed in A by (R, p): X_AB^T I_B X_AB.
Mat6 toParent(const Mat3& R, const Vec3& p, const Mat6& I_B) {
  const Mat6 X = Transform::fromPose(R, p).matrix();
  return X.transpose() * I_B * X;
}

Mat3 entries(double xx, double yy, double zz, double xy, double xz, double yz) {
  Mat3 J;
  J << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return J;
}

/// Dynamics and kinematics of two models agree at random states.
void expectSameDynamics(const Model& a, const Model& b, double tol) {
  ASSERT_EQ(a.dof(), b.dof());
  const int n = a.dof();
  Data da(a), db(b);
  std::mt19937 rng(7);
  for (int k = 0; k < 10; ++k) {
    const VectorX q = randomVector(n, rng, 2.5), qd = randomVector(n, rng, 2.0),
                  qdd = randomVector(n, rng, 3.0);
    EXPECT_LT(relErr(rnea(a, da, q, qd, qd, qdd), rnea(b, db, q, qd, qd, qdd)), tol);
    EXPECT_LT(relErr(crba(a, da, q), crba(b, db, q)), tol);
    EXPECT_LT(relErr(gravityTorque(a, da, q), gravityTorque(b, db, q)), tol);
    forwardKinematics(a, da, q);
    forwardKinematics(b, db, q);
    for (int i = 1; i <= n; ++i) EXPECT_LT(relErr(framePose(da, i), framePose(db, i)), tol) << "frame " << i;
    EXPECT_LT(relErr(flangePose(da), flangePose(db)), tol);
  }
}

/// Model::panda() with the franka_ros hand (fixed at the flange, rotated -pi/4 about z) merged into link 7.
Model pandaWithHand() {
  Model m = Model::panda();
  const Mat6 I_hand =
      bodyInertia(0.73, Vec3(-0.01, 0, 0.03), Mat3::Identity(), entries(0.001, 0.0025, 0.0017, 0, 0, 0));
  const Mat6 I7 = spatialInertia(m.joints[6].W) + toParent(rotZ(-kHalfPi / 2), Vec3(0, 0, 0.107), I_hand);
  m.joints[6].W = paramsOf(I7);
  return m;
}

void expectLoadError(const std::string& urdf, const std::string& root, const std::string& tip,
                     const std::string& expected) {
  try {
    parseUrdf(urdf, root, tip, "test.urdf");
    ADD_FAILURE() << "no LoadError; expected '" << expected << "'";
  } catch (const LoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(expected), std::string::npos) << "message: " << what << "\nexpected: " << expected;
    EXPECT_EQ(what.rfind("test.urdf: ", 0), 0u) << what;
  }
}

std::string robot(const std::string& body) {
  return "<robot name=\"t\">" + body + "</robot>";
}
std::string massLink(const std::string& name) {
  return "<link name=\"" + name +
         "\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" "
         "iyz=\"0\"/></inertial></link>";
}
std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/>" + extra + "</joint>";
}
const std::string kLimit = "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>";

}  // namespace

TEST(UrdfPanda, MatchesDhModelWithHandMergedIntoLink7) {
  Model u = loadUrdf(kPandaUrdf, "panda_link0", "panda_link8");
  const Model ref = pandaWithHand();
  EXPECT_EQ(u.name, "panda");
  ASSERT_EQ(u.dof(), 7);
  EXPECT_EQ(u.joints[0].name, "panda_joint1");
  EXPECT_EQ(u.link_names[6], "panda_link7");
  for (int i = 0; i < 7; ++i) EXPECT_LT(relErr(u.joints[i].W, ref.joints[i].W), 1e-13) << "link " << i + 1;
  EXPECT_LT(relErr(u.X_flange.matrix(), ref.X_flange.matrix()), 1e-15);
  EXPECT_EQ(u.gravity, Vec3(0, 0, -9.81));  // URDF carries no gravity: the Model default stays
  u.gravity = ref.gravity;
  expectSameDynamics(u, ref, 1e-12);

  // Limits and friction from <limit> and <dynamics>; URDF has no acceleration limit and no friction offset.
  ASSERT_TRUE(u.limits.hasPosition());
  EXPECT_EQ(u.limits.q_min, ref.limits.q_min);
  EXPECT_EQ(u.limits.q_max, ref.limits.q_max);
  EXPECT_EQ(u.limits.qd_max, ref.limits.qd_max);
  EXPECT_EQ(u.limits.tau_max, ref.limits.tau_max);
  EXPECT_TRUE((u.limits.qdd_max.array() == std::numeric_limits<double>::infinity()).all());
  EXPECT_EQ(u.friction.viscous, ref.friction.viscous);
  EXPECT_EQ(u.friction.coulomb, ref.friction.coulomb);
  EXPECT_TRUE(u.friction.offset.isZero(0.0));
}

TEST(UrdfPanda, WithoutHandEqualsBuiltInPanda) {
  std::string text = readFile(kPandaUrdf);
  const auto b = text.find("<link name=\"panda_hand\">");
  const auto e = text.find("</link>", b);
  ASSERT_NE(b, std::string::npos);
  text.replace(b, e + 7 - b, "<link name=\"panda_hand\"/>");
  Model u = parseUrdf(text, "panda_link0", "panda_link8");
  const Model ref = Model::panda();
  u.gravity = ref.gravity;
  for (int i = 0; i < 7; ++i) EXPECT_LT(relErr(u.joints[i].W, ref.joints[i].W), 1e-15) << "link " << i + 1;
  expectSameDynamics(u, ref, 1e-12);
}

TEST(UrdfPanda, HandAsTipGivesRotatedFlangeAndSameDynamics) {
  Model u = loadUrdf(kPandaUrdf, "panda_link0", "panda_hand");
  Model ref = pandaWithHand();
  ref.X_flange = Transform::fromPose(rotZ(-kHalfPi / 2), Vec3(0, 0, 0.107));
  u.gravity = ref.gravity;
  expectSameDynamics(u, ref, 1e-12);
  // A sub-chain: frames are relative to the new root, so link 3..7 of the arm starting at panda_link2.
  const Model sub = loadUrdf(kPandaUrdf, "panda_link2", "panda_link8");
  ASSERT_EQ(sub.dof(), 5);
  EXPECT_EQ(sub.joints[0].name, "panda_joint3");
  EXPECT_LT(relErr(sub.joints[0].X_tree.matrix(), ref.joints[2].X_tree.matrix()), 1e-15);
}

// A chain with every feature: fixed joints before the first moving joint (pose kept, mass ignored), skewed
// and unnormalized axes, rpy origins, inertial rpy, a prismatic and a continuous joint, a fixed link merged
// in the middle of the path, a fixed side branch merged, a moving side branch ignored, a fixed tail as
// flange.
TEST(UrdfGeneral, MatchesHandBuiltModel) {
  auto inertial = [](const char* xyz, const char* rpy_, double m, const char* I) {
    return std::string("<inertial><origin xyz=\"") + xyz + "\" rpy=\"" + rpy_ + "\"/><mass value=\"" +
           std::to_string(m) + "\"/><inertia " + I + "/></inertial>";
  };
  const char* I1 = "ixx=\"0.05\" iyy=\"0.04\" izz=\"0.03\" ixy=\"0.002\" ixz=\"-0.001\" iyz=\"0.003\"";
  const char* I2 = "ixx=\"0.02\" iyy=\"0.03\" izz=\"0.025\" ixy=\"0\" ixz=\"0\" iyz=\"0\"";
  const std::string text =
      robot("<link name=\"world\"/>" +
            joint("mount", "fixed", "world", "base", "<origin xyz=\"0.1 0.2 0.3\" rpy=\"0.3 0 0.5\"/>") +
            "<link name=\"base\">" + inertial("0 0 0", "0 0 0", 5.0, I2) + "</link>" +
            joint("j1", "revolute", "base", "l1",
                  "<origin xyz=\"0.01 -0.02 0.15\" rpy=\"0.1 -0.2 0.3\"/><axis xyz=\"0.3 -0.5 0.8\"/>"
                  "<limit lower=\"-2\" upper=\"2.5\" velocity=\"3\" effort=\"40\"/><dynamics damping=\"0.2\" "
                  "friction=\"0.1\"/>") +
            "<link name=\"l1\">" + inertial("0.02 0.01 0.05", "0.4 0.5 -0.6", 2.0, I1) + "</link>" +
            joint("f1", "fixed", "l1", "l1b", "<origin xyz=\"0 0.05 0.1\" rpy=\"0 0.7 0\"/>") +
            "<link name=\"l1b\">" + inertial("0.01 0 0.02", "0.2 0 0.1", 0.5, I2) + "</link>" +
            joint("side_moving", "revolute", "l1", "arm_b", "<origin xyz=\"0.3 0 0\"/>" + kLimit) +
            massLink("arm_b") +
            joint("j2", "prismatic", "l1b", "l2",
                  "<origin xyz=\"0.2 0 0\" rpy=\"-0.5 0.2 0.1\"/><axis xyz=\"1 1 0\"/>"
                  "<limit lower=\"0\" upper=\"0.3\" velocity=\"0.5\" effort=\"100\"/>") +
            "<link name=\"l2\">" + inertial("-0.03 0.02 0.01", "1.0 0.2 0.3", 1.5, I1) + "</link>" +
            joint("sensor_mount", "fixed", "l2", "sensor", "<origin xyz=\"0 0 0.04\" rpy=\"0.5 0.5 0.5\"/>") +
            "<link name=\"sensor\">" + inertial("0.01 0.01 0", "0 0 0", 0.3, I2) + "</link>" +
            joint("j3", "continuous", "l2", "l3",
                  "<origin xyz=\"0 0.1 0.05\" rpy=\"0 0 1.2\"/><axis xyz=\"0 1 0\"/>") +
            "<link name=\"l3\"/>" +
            joint("f2", "fixed", "l3", "tool", "<origin xyz=\"0.05 0 0.12\" rpy=\"0.2 -0.1 0.3\"/>") +
            "<link name=\"tool\">" + inertial("0 0 0.03", "0 0.3 0", 0.8, I2) + "</link>");
  const Model u = parseUrdf(text, "world", "tool");

  const Mat3 J1 = entries(0.05, 0.04, 0.03, 0.002, -0.001, 0.003), J2 = entries(0.02, 0.03, 0.025, 0, 0, 0);
  const double inf = std::numeric_limits<double>::infinity();
  Model ref;
  ref.joints.resize(3);
  ref.joints[0].X_tree =
      Transform::fromPose(rpy(0.3, 0, 0.5) * rpy(0.1, -0.2, 0.3),
                          Vec3(0.1, 0.2, 0.3) + rpy(0.3, 0, 0.5) * Vec3(0.01, -0.02, 0.15));
  ref.joints[0].axis = Vec3(0.3, -0.5, 0.8).normalized();
  ref.joints[0].W = paramsOf(bodyInertia(2.0, Vec3(0.02, 0.01, 0.05), rpy(0.4, 0.5, -0.6), J1) +
                             toParent(rpy(0, 0.7, 0), Vec3(0, 0.05, 0.1),
                                      bodyInertia(0.5, Vec3(0.01, 0, 0.02), rpy(0.2, 0, 0.1), J2)));
  ref.joints[1].type = JointType::Prismatic;
  ref.joints[1].X_tree = Transform::fromPose(rpy(0, 0.7, 0) * rpy(-0.5, 0.2, 0.1),
                                             Vec3(0, 0.05, 0.1) + rpy(0, 0.7, 0) * Vec3(0.2, 0, 0));
  ref.joints[1].axis = Vec3(1, 1, 0).normalized();
  ref.joints[1].W = paramsOf(bodyInertia(1.5, Vec3(-0.03, 0.02, 0.01), rpy(1.0, 0.2, 0.3), J1) +
                             toParent(rpy(0.5, 0.5, 0.5), Vec3(0, 0, 0.04),
                                      bodyInertia(0.3, Vec3(0.01, 0.01, 0), Mat3::Identity(), J2)));
  ref.joints[2].X_tree = Transform::fromPose(rpy(0, 0, 1.2), Vec3(0, 0.1, 0.05));
  ref.joints[2].axis = Vec3::UnitY();
  ref.joints[2].W = paramsOf(toParent(rpy(0.2, -0.1, 0.3), Vec3(0.05, 0, 0.12),
                                      bodyInertia(0.8, Vec3(0, 0, 0.03), rpy(0, 0.3, 0), J2)));
  ref.X_flange = Transform::fromPose(rpy(0.2, -0.1, 0.3), Vec3(0.05, 0, 0.12));
  ref.finalize();

  ASSERT_EQ(u.dof(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(u.joints[i].type, ref.joints[i].type) << i;
    EXPECT_LT(relErr(u.joints[i].X_tree.matrix(), ref.joints[i].X_tree.matrix()), 1e-14) << i;
    EXPECT_LT(relErr(u.joints[i].axis, ref.joints[i].axis), 1e-15) << i;
    EXPECT_LT(relErr(u.joints[i].W, ref.joints[i].W), 1e-14) << i;
  }
  EXPECT_LT(relErr(u.X_flange.matrix(), ref.X_flange.matrix()), 1e-14);
  expectSameDynamics(u, ref, 1e-12);

  EXPECT_EQ(u.link_names, (std::vector<std::string>{"l1", "l2", "l3"}));
  EXPECT_EQ(u.joints[2].name, "j3");
  EXPECT_EQ(u.limits.q_min, (VectorX(3) << -2, 0, -inf).finished());
  EXPECT_EQ(u.limits.q_max, (VectorX(3) << 2.5, 0.3, inf).finished());
  EXPECT_EQ(u.limits.qd_max, (VectorX(3) << 3, 0.5, inf).finished());
  EXPECT_EQ(u.limits.tau_max, (VectorX(3) << 40, 100, inf).finished());
  EXPECT_EQ(u.friction.viscous, (VectorX(3) << 0.2, 0, 0).finished());
  EXPECT_EQ(u.friction.coulomb, (VectorX(3) << 0.1, 0, 0).finished());
}

TEST(UrdfErrors, EveryPathNamesSourceElementAndReason) {
  const std::string ok =
      robot("<link name=\"a\"/>" + massLink("b") + massLink("c") + joint("j1", "revolute", "a", "b", kLimit) +
            joint("j2", "revolute", "a", "c", kLimit));
  EXPECT_NO_THROW(parseUrdf(ok, "a", "b"));
  expectLoadError("not xml <", "a", "b", "invalid URDF");
  expectLoadError(robot("<link name=\"a\"/>" + massLink("b") + joint("j", "revolute", "a", "b")), "a", "b",
                  "invalid URDF: Joint [j] is of type REVOLUTE but it does not specify limits");
  expectLoadError(ok, "nope", "b", "root link 'nope': no such link (links: 'a', 'b', 'c')");
  expectLoadError(ok, "a", "nope", "tip link 'nope': no such link (links: 'a', 'b', 'c')");
  expectLoadError(ok, "b", "c", "tip link 'c': is not below root link 'b'");
  expectLoadError(ok, "b", "a", "tip link 'a': is not below root link 'b'");
  expectLoadError(ok, "a", "a", "chain 'a' -> 'a': has no moving joint");
  expectLoadError(robot("<link name=\"a\"/>" + massLink("b") + joint("j", "fixed", "a", "b")), "a", "b",
                  "chain 'a' -> 'b': has no moving joint");
  expectLoadError(robot("<link name=\"a\"/>" + massLink("b") + joint("j", "floating", "a", "b")), "a", "b",
                  "joint 'j': unsupported joint type 'floating'");
  expectLoadError(robot("<link name=\"a\"/>" + massLink("b") + joint("j", "planar", "a", "b", kLimit)), "a",
                  "b", "joint 'j': unsupported joint type 'planar'");
  expectLoadError(robot("<link name=\"a\"/>" + massLink("b") +
                        joint("j", "continuous", "a", "b", "<axis xyz=\"0 0 0\"/>")),
                  "a", "b", "joint 'j' <axis>: zero axis");
  expectLoadError(robot("<link name=\"a\"/><link name=\"b\"/>" + joint("j", "continuous", "a", "b")), "a",
                  "b", "chain 'a' -> 'b': has no mass");
  expectLoadError(
      robot("<link name=\"a\"/>" + massLink("b") +
            joint("j", "revolute", "a", "b", "<limit lower=\"1\" upper=\"0\" velocity=\"1\" effort=\"1\"/>")),
      "a", "b", "joint 'j' <limit>: lower (1.000000) is above upper (0.000000)");
  expectLoadError(
      robot("<link name=\"a\"/>" + massLink("b") + massLink("c") + joint("j1", "revolute", "a", "b", kLimit) +
            joint("j2", "revolute", "b", "c", kLimit + "<mimic joint=\"j1\"/>")),
      "a", "c", "joint 'j2': mimic joints are not supported (joint 'j1')");
  auto badInertia = [](const std::string& I) {
    return robot("<link name=\"a\"/><link name=\"b\"><inertial><mass value=\"1\"/><inertia " + I +
                 "/></inertial></link>" + joint("j", "continuous", "a", "b"));
  };
  expectLoadError(badInertia("ixx=\"0.1\" iyy=\"0.1\" izz=\"0.3\" ixy=\"0\" ixz=\"0\" iyz=\"0\""), "a", "b",
                  "link 'b' <inertial>: principal moments violate the triangle inequality");
  expectLoadError(badInertia("ixx=\"0.1\" iyy=\"-0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\""), "a", "b",
                  "link 'b' <inertial>: inertia about the CoM is not positive definite");
  expectLoadError(
      robot("<link name=\"a\"/><link name=\"b\"><inertial><mass value=\"-1\"/><inertia ixx=\"0.1\" "
            "iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>" +
            joint("j", "continuous", "a", "b")),
      "a", "b", "link 'b' <inertial>: mass must be > 0");
  // A bad inertial merged through a fixed joint is reported too; a zero placeholder inertial is massless.
  expectLoadError(
      robot("<link name=\"a\"/>" + massLink("b") + joint("j", "continuous", "a", "b") +
            joint("f", "fixed", "b", "c") +
            "<link name=\"c\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.3\" "
            "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"),
      "a", "b", "link 'c' <inertial>");
  EXPECT_NO_THROW(
      parseUrdf(robot("<link name=\"a\"/>" + massLink("b") + joint("j", "continuous", "a", "b") +
                      joint("f", "fixed", "b", "c") +
                      "<link name=\"c\"><inertial><mass value=\"0\"/><inertia ixx=\"0\" iyy=\"0\" "
                      "izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"),
                "a", "b"));
}

TEST(UrdfErrors, FileErrorsNameThePath) {
  try {
    loadUrdf("/nonexistent/robot.urdf", "a", "b");
    ADD_FAILURE() << "no LoadError";
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/robot.urdf: cannot open file (No such file or directory)");
  }
  try {
    loadUrdf(kPandaUrdf, "panda_link0", "panda_link9");
    ADD_FAILURE() << "no LoadError";
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(kPandaUrdf + ": tip link 'panda_link9': no such link (links: ", 0),
              0u)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(", ... (12 links)"), std::string::npos) << e.what();
  }
}

// Root and tip default to the tree's root and its only leaf; a branching tree names the leaves to choose from.
TEST(UrdfDefaults, RootAndTipAreTheChainEnds) {
  const std::string text = readFile(kPandaUrdf);
  const Model explicit_ends = parseUrdf(text, "panda_link0", "panda_hand");
  const Model default_root = parseUrdf(text, "", "panda_hand");
  EXPECT_EQ(default_root.linkParameters(), explicit_ends.linkParameters());
  EXPECT_EQ(default_root.X_flange.matrix(), explicit_ends.X_flange.matrix());
  expectLoadError(text, "", "",
                  "tip link: the tree below 'panda_link0' has 2 leaves, choose the tip (candidates: "
                  "'panda_leftfinger', 'panda_rightfinger')");
  const std::string chain =
      robot("<link name=\"a\"/>" + massLink("b") + massLink("c") + joint("j1", "revolute", "a", "b", kLimit) +
            joint("j2", "revolute", "b", "c", kLimit));
  const Model ends = parseUrdf(chain);
  EXPECT_EQ(ends.dof(), 2);
  EXPECT_EQ(ends.link_names.back(), "c");
  EXPECT_EQ(ends.linkParameters(), parseUrdf(chain, "a", "c").linkParameters());
  const std::string branching =
      robot("<link name=\"a\"/>" + massLink("b") + massLink("c") + joint("j1", "revolute", "a", "b", kLimit) +
            joint("j2", "revolute", "a", "c", kLimit));
  expectLoadError(branching, "", "", "tip link: the tree below 'a' has 2 leaves, choose the tip (candidates: 'b', 'c')");
  EXPECT_EQ(parseUrdf(branching, "", "c").dof(), 1);
}
