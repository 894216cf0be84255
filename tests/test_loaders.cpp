// DH-YAML loader: every error path (message names the source, the field and the reason), a minimal successful
// parse with its defaults, the shipped Panda file, and RigidBodyInertia conversions and validity checks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <random>
#include <string>

#include "rclrc/model/loaders.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using rclrc::test::relErr;

namespace {

const std::string kJoint0 =
    "a: 0.0, alpha: 0.0, d: 0.3, mass: 2.0, com: [0.0, 0.0, 0.1], inertia: [0.02, 0.02, 0.01, 0.0, 0.0, 0.0]";
const std::string kJoint1 =
    "a: 0.4, alpha: 1.5707963267948966, d: 0.1, mass: 1.0, com: [0.1, 0.0, 0.0], "
    "inertia: [0.01, 0.02, 0.02, 0.001, 0.0, 0.0]";

std::string doc(const std::string& joint1 = kJoint1, const std::string& extra = "") {
  return "name: two\njoints:\n  - {" + kJoint0 + "}\n  - {" + joint1 + "}\n" + extra;
}

/// kJoint1 with one substring replaced (the substring must occur).
std::string joint1With(const std::string& from, const std::string& to) {
  std::string s = kJoint1;
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

/// Parsing must throw LoadError whose message contains every one of `parts`.
void expectError(const std::string& text, std::initializer_list<std::string> parts) {
  try {
    (void)parseDhYaml(text, "test.yaml");
    ADD_FAILURE() << "no LoadError for:\n" << text;
  } catch (const LoadError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("test.yaml: ", 0), 0u) << msg;  // the source comes first
    for (const std::string& p : parts)
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what() << "\nfor:\n" << text;
  }
}

}  // namespace

TEST(DhYamlErrors, MissingFields) {
  expectError(doc(joint1With("mass: 1.0, ", "")), {"joints[1].mass", "missing"});
  expectError(doc(joint1With("a: 0.4, ", "")), {"joints[1].a", "missing"});
  expectError(doc(joint1With("alpha: 1.5707963267948966, ", "")), {"joints[1].alpha", "missing"});
  expectError(doc(joint1With("d: 0.1, ", "")), {"joints[1].d", "missing"});
  expectError(doc(joint1With(", inertia: [0.01, 0.02, 0.02, 0.001, 0.0, 0.0]", "")),
              {"joints[1].inertia", "missing"});
  expectError(doc(joint1With("com: [0.1, 0.0, 0.0], ", "")), {"joints[1].com", "missing"});
  expectError("name: x\n", {"joints", "missing"});
  expectError(doc(joint1With("mass: 1.0", "mass: ")), {"joints[1].mass", "expected a number"});  // null value
}

TEST(DhYamlErrors, IllTypedFields) {
  expectError(doc(joint1With("mass: 1.0", "mass: heavy")),
              {"joints[1].mass", "expected a number", "'heavy'"});
  expectError(doc(joint1With("mass: 1.0", "mass: [1.0]")), {"joints[1].mass", "expected a number"});
  expectError(doc(joint1With("mass: 1.0", "mass: 1.0kg")), {"joints[1].mass", "expected a number"});
  expectError(doc(joint1With("d: 0.1", "d: {x: 1}")), {"joints[1].d", "expected a number"});
  expectError(doc(joint1With("com: [0.1, 0.0, 0.0]", "com: 0.1")), {"joints[1].com", "expected a list of 3"});
  expectError(doc(joint1With("com: [0.1, 0.0, 0.0]", "com: [0.1, x, 0.0]")), {"joints[1].com[1]", "'x'"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, type: [revolute]")), {"joints[1].type", "expected a string"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, name: {n: 1}")), {"joints[1].name", "expected a string"});
  expectError("name: [a, b]\njoints:\n  - {" + kJoint0 + "}\n", {"name", "expected a string"});
  expectError("joints: {a: 1}\n", {"joints", "non-empty list"});
  expectError("joints: []\n", {"joints", "non-empty list"});
  expectError("joints: [1, 2]\n", {"joints[0]", "expected a mapping"});
  expectError("- 1\n- 2\n", {"document", "expected a mapping"});
  expectError("", {"document", "expected a mapping"});
  expectError(doc(kJoint1, "gravity: 9.81\n"), {"gravity", "expected a list of 3"});
  expectError(doc(kJoint1, "flange: 0.1\n"), {"flange", "expected a mapping"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, friction: 0.1")),
              {"joints[1].friction", "expected a mapping"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, limits: {q_min: low}")), {"joints[1].limits.q_min", "'low'"});
}

TEST(DhYamlErrors, NonFiniteNumbers) {
  expectError(doc(joint1With("mass: 1.0", "mass: .nan")), {"joints[1].mass", "finite", ".nan"});
  expectError(doc(joint1With("d: 0.1", "d: .inf")), {"joints[1].d", "finite", ".inf"});
  expectError(doc(joint1With("d: 0.1", "d: -.inf")), {"joints[1].d", "finite"});
  expectError(doc(joint1With("com: [0.1, 0.0, 0.0]", "com: [0.1, .NaN, 0.0]")),
              {"joints[1].com[1]", "finite"});
  expectError(doc(joint1With("0.001, 0.0, 0.0]", "0.001, .inf, 0.0]")), {"joints[1].inertia[4]", "finite"});
  expectError(doc(kJoint1, "gravity: [0, 0, .nan]\n"), {"gravity[2]", "finite"});
  expectError(doc(kJoint1, "home: [0, .inf]\n"), {"home[1]", "finite"});
  expectError(doc(kJoint1, "flange: {d: .nan}\n"), {"flange.d", "finite"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, friction: {viscous: .nan}")),
              {"joints[1].friction.viscous", "finite"});
}

TEST(DhYamlErrors, WrongListLengths) {
  expectError(doc(joint1With("com: [0.1, 0.0, 0.0]", "com: [0.1, 0.0]")),
              {"joints[1].com", "expected 3 numbers, got 2"});
  expectError(doc(joint1With("0.001, 0.0, 0.0]", "0.001, 0.0, 0.0, 0.0]")),
              {"joints[1].inertia", "expected 6 numbers, got 7"});
  expectError(doc(kJoint1, "gravity: [0, -9.81]\n"), {"gravity", "expected 3 numbers, got 2"});
  expectError(doc(kJoint1, "home: [0, 0, 0]\n"), {"home", "expected 2 numbers, got 3"});
}

TEST(DhYamlErrors, PhysicallyInvalidLinks) {
  expectError(doc(joint1With("mass: 1.0", "mass: -1.0")), {"joints[1].mass", "mass must be > 0"});
  expectError(doc(joint1With("mass: 1.0", "mass: 0")), {"joints[1].mass", "mass must be > 0"});
  // Not positive definite: a negative principal moment.
  expectError(doc(joint1With("[0.01, 0.02, 0.02, 0.001,", "[-0.01, 0.02, 0.02, 0.001,")),
              {"joints[1].inertia", "not positive definite"});
  // Not positive definite through a large product of inertia (positive diagonal).
  expectError(doc(joint1With("[0.01, 0.02, 0.02, 0.001,", "[0.01, 0.02, 0.02, 0.05,")),
              {"joints[1].inertia", "not positive definite"});
  // Positive definite but 0.01 + 0.01 < 0.05: violates the triangle inequality.
  expectError(doc(joint1With("[0.01, 0.02, 0.02, 0.001,", "[0.01, 0.01, 0.05, 0.0,")),
              {"joints[1].inertia", "triangle inequality"});
}

TEST(DhYamlErrors, UnknownKeysAndUnsupportedJointType) {
  expectError(doc(joint1With("a: 0.4", "a: 0.4, masss: 1.0")), {"joints[1].masss", "unknown key", "mass"});
  expectError(doc(kJoint1, "gravitation: [0, 0, -9.81]\n"), {"gravitation", "unknown key"});
  expectError(doc(kJoint1, "flange: {z: 0.1}\n"), {"flange.z", "unknown key"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, friction: {static: 0.1}")),
              {"joints[1].friction.static", "unknown key"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, limits: {q_low: 0.1}")),
              {"joints[1].limits.q_low", "unknown key"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, type: spherical")),
              {"joints[1].type", "unsupported joint type 'spherical'", "revolute or prismatic"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, type: Revolute")), {"joints[1].type", "'Revolute'"});
}

TEST(DhYamlErrors, InconsistentLimitsAndFriction) {
  expectError(doc(joint1With("a: 0.4", "a: 0.4, limits: {q_min: 1.0, q_max: -1.0}")),
              {"joints[1].limits", "q_min must be below q_max"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, limits: {qd_max: 0}")), {"joints[1].limits.qd_max", "> 0"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, limits: {tau_max: -5}")),
              {"joints[1].limits.tau_max", "> 0"});
  expectError(doc(joint1With("a: 0.4", "a: 0.4, friction: {coulomb_smoothing: -0.1}")),
              {"joints[1].friction.coulomb_smoothing", ">= 0"});
}

TEST(DhYamlErrors, InvalidYamlSyntax) {
  expectError("joints: [\n  - {a: 0\n", {"invalid YAML"});
  expectError("joints:\n  - {a: 0, a: }}\n", {"invalid YAML"});
  expectError("joints:\n  - a: 0\n   b: 1\n", {"invalid YAML", "line 3"});
  expectError("name: a\tb: c\n", {"invalid YAML", "line 1"});
}

TEST(DhYamlErrors, DuplicateAndNonScalarKeys) {
  expectError(doc(joint1With("d: 0.1", "d: 0.1, d: 0.2")), {"joints[1].d", "duplicate key"});
  expectError(doc(kJoint1, "joints: []\n"), {"joints", "duplicate key"});
  expectError("? [a, b]\n: 1\njoints: []\n", {"document", "keys must be plain names"});
}

TEST(DhYamlErrors, FilesThatCannotBeRead) {
  const std::string missing = "/nonexistent/dir/robot.yaml";
  try {
    (void)loadDhYaml(missing);
    ADD_FAILURE() << "no error";
  } catch (const LoadError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(missing), std::string::npos) << msg;
    EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  }
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    (void)loadDhYaml(dir);
    ADD_FAILURE() << "no error";
  } catch (const LoadError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(dir), std::string::npos) << msg;
    EXPECT_NE(msg.find("cannot read"), std::string::npos) << msg;
  }
  // Errors found in a file name the file path.
  const std::string path = (std::filesystem::temp_directory_path() / "rclrc_test_loaders_bad.yaml").string();
  {
    std::ofstream out(path);
    out << doc(joint1With("mass: 1.0", "mass: -2"));
  }
  try {
    (void)loadDhYaml(path);
    ADD_FAILURE() << "no error";
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": joints[1].mass: ", 0), 0u) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(DhYamlParse, MinimalTwoJointFileAndDefaults) {
  const Model m = parseDhYaml(doc(), "test.yaml");
  ASSERT_EQ(m.dof(), 2);
  EXPECT_EQ(m.name, "two");
  EXPECT_EQ(m.joints[0].name, "joint1");
  EXPECT_EQ(m.joints[1].name, "joint2");
  EXPECT_EQ(m.link_names, (std::vector<std::string>{"link1", "link2"}));
  for (const Joint& j : m.joints) {
    EXPECT_EQ(j.type, JointType::Revolute);
    EXPECT_EQ(j.axis, Vec3::UnitZ());
  }
  EXPECT_EQ(m.gravity, Vec3(0.0, 0.0, -9.81));
  // Defaults: no friction, zero home, no limits, identity flange.
  for (const VectorX* v :
       {&m.friction.viscous, &m.friction.coulomb, &m.friction.offset, &m.friction.smoothing, &m.home}) {
    ASSERT_EQ(v->size(), 2);
    EXPECT_TRUE(v->isZero(0.0));
  }
  EXPECT_FALSE(m.limits.hasPosition());
  EXPECT_FALSE(m.limits.hasVelocity());
  EXPECT_FALSE(m.limits.hasAcceleration());
  EXPECT_FALSE(m.limits.hasTorque());
  EXPECT_TRUE(m.X_flange.E.isIdentity(0.0));
  EXPECT_TRUE(m.X_flange.r.isZero(0.0));
  // Joint 1: pure TransZ(d); joint 2: RotX(alpha) TransX(a) TransZ(d) (modified DH, offset 0).
  EXPECT_TRUE(m.joints[0].X_tree.rotation().isIdentity(0.0));
  EXPECT_LE(relErr(m.joints[0].X_tree.translation(), Vec3(0, 0, 0.3)), 1e-15);
  const double al = 1.5707963267948966;
  EXPECT_LE(relErr(m.joints[1].X_tree.rotation(), rotX(al)), 1e-15);
  EXPECT_LE(relErr(m.joints[1].X_tree.translation(), Vec3(0.4, -std::sin(al) * 0.1, std::cos(al) * 0.1)),
            1e-15);
  // Link parameters W_i about the frame origin: J_o = J_c + m (c^T c I - c c^T).
  Vec10 W1;
  W1 << 1.0, 0.1, 0.0, 0.0, 0.01, 0.02 + 0.01, 0.02 + 0.01, 0.001, 0.0, 0.0;
  EXPECT_LE(relErr(m.joints[1].W, W1), 1e-15);
}

TEST(DhYamlParse, OptionalFields) {
  const std::string j1 = joint1With("a: 0.4", "name: elbow, type: prismatic, offset: 0.5, a: 0.4") +
                         ", friction: {viscous: 0.2, coulomb: 0.3, offset: -0.1, coulomb_smoothing: 0.01}" +
                         ", limits: {q_min: -1, q_max: 2, tau_max: 50}";
  const Model m = parseDhYaml(doc(j1, "gravity: [0, 0, -9.80665]\nhome: [0.1, 0.2]\nflange: {d: 0.107}\n"));
  EXPECT_EQ(m.joints[1].name, "elbow");
  EXPECT_EQ(m.joints[1].type, JointType::Prismatic);
  EXPECT_LE(relErr(m.joints[1].X_tree.rotation(), Mat3(rotX(1.5707963267948966) * rotZ(0.5))), 1e-15);
  EXPECT_EQ(m.friction.viscous, Eigen::Vector2d(0.0, 0.2));
  EXPECT_EQ(m.friction.coulomb, Eigen::Vector2d(0.0, 0.3));
  EXPECT_EQ(m.friction.offset, Eigen::Vector2d(0.0, -0.1));
  EXPECT_EQ(m.friction.smoothing, Eigen::Vector2d(0.0, 0.01));
  EXPECT_EQ(m.home, Eigen::Vector2d(0.1, 0.2));
  EXPECT_EQ(m.gravity, Vec3(0, 0, -9.80665));
  EXPECT_EQ(m.X_flange.r, Vec3(0, 0, 0.107));
  // Limits on one joint only: the others are unbounded.
  ASSERT_TRUE(m.limits.hasPosition());
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(m.limits.q_min, Eigen::Vector2d(-inf, -1.0));
  EXPECT_EQ(m.limits.q_max, Eigen::Vector2d(inf, 2.0));
  EXPECT_EQ(m.limits.qd_max, Eigen::Vector2d(inf, inf));
  EXPECT_EQ(m.limits.tau_max, Eigen::Vector2d(inf, 50.0));
}

TEST(DhYamlParse, ShippedPandaFileEqualsBuiltInModel) {
  const Model f = loadDhYaml(RCLRC_SOURCE_DIR "/models/panda.yaml");
  const Model b = Model::panda();
  ASSERT_EQ(f.dof(), 7);
  ASSERT_EQ(b.dof(), 7);
  EXPECT_EQ(f.name, b.name);
  EXPECT_EQ(f.gravity, b.gravity);
  EXPECT_EQ(f.link_names, b.link_names);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(f.joints[i].name, b.joints[i].name);
    EXPECT_EQ(f.joints[i].type, b.joints[i].type);
    EXPECT_EQ(f.joints[i].axis, b.joints[i].axis);
    EXPECT_EQ(f.joints[i].X_tree.E, b.joints[i].X_tree.E);
    EXPECT_EQ(f.joints[i].X_tree.r, b.joints[i].X_tree.r);
    EXPECT_EQ(f.joints[i].W, b.joints[i].W);
  }
  EXPECT_EQ(f.X_flange.E, b.X_flange.E);
  EXPECT_EQ(f.X_flange.r, b.X_flange.r);
  EXPECT_EQ(f.frictionParameters(), b.frictionParameters());
  EXPECT_EQ(f.friction.smoothing, b.friction.smoothing);
  EXPECT_EQ(f.home, b.home);
  EXPECT_EQ(f.limits.q_min, b.limits.q_min);
  EXPECT_EQ(f.limits.q_max, b.limits.q_max);
  EXPECT_EQ(f.limits.qd_max, b.limits.qd_max);
  EXPECT_EQ(f.limits.qdd_max, b.limits.qdd_max);
  EXPECT_EQ(f.limits.tau_max, b.limits.tau_max);
  EXPECT_EQ(f.gravity, Vec3(0, 0, -9.80665));
  EXPECT_DOUBLE_EQ(f.joints[0].W[kM], 4.970684);
}

TEST(RigidBodyInertiaTest, ParameterRoundTrips) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> U(-1.0, 1.0), P(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    RigidBodyInertia b;
    b.mass = 0.1 + 5.0 * P(rng);
    b.com = Vec3(U(rng), U(rng), U(rng)) * 0.3;
    const Vec3 e(0.01 + P(rng), 0.01 + P(rng), 0.01 + P(rng));
    const Vec3 pm(e[1] + e[2], e[0] + e[2], e[0] + e[1]);  // sums of positives: triangle inequality holds
    const Mat3 Q = rotAxis(Vec3(U(rng), U(rng), U(rng)).normalized(), 3.0 * U(rng));
    b.inertia_com = Q * pm.asDiagonal() * Q.transpose();
    EXPECT_TRUE(b.isPhysicallyValid());
    const Vec10 W = b.toParameters();
    const RigidBodyInertia r = RigidBodyInertia::fromParameters(W);
    EXPECT_NEAR(r.mass, b.mass, 1e-15);
    EXPECT_LE(relErr(r.com, b.com), 1e-14);
    EXPECT_LE(relErr(r.inertia_com, b.inertia_com), 1e-13);
    EXPECT_LE(relErr(r.toParameters(), W), 1e-13);
    // W holds J about the origin: J_o = J_c + m (c^T c I - c c^T), i.e. the parallel-axis theorem.
    EXPECT_LE(relErr(b.inertiaOrigin(), b.inertia_com + b.mass * (b.com.squaredNorm() * Mat3::Identity() -
                                                                  b.com * b.com.transpose())),
              1e-15);
    EXPECT_EQ(W[kM], b.mass);
    EXPECT_LE(relErr(Vec3(W.segment<3>(kMCx)), Vec3(b.mass * b.com)), 1e-15);
  }
  // URDF entry order [Ixx, Iyy, Izz, Ixy, Ixz, Iyz].
  Eigen::Matrix<double, 6, 1> e;
  e << 1, 2, 3, 4, 5, 6;
  Mat3 J;
  J << 1, 4, 5, 4, 2, 6, 5, 6, 3;
  EXPECT_EQ(RigidBodyInertia::inertiaFromEntries(e), J);
}

TEST(RigidBodyInertiaTest, PhysicalValidity) {
  auto body = [](double m, const Vec3& diag, const Vec3& off = Vec3::Zero()) {
    RigidBodyInertia b;
    b.mass = m;
    b.com = Vec3(0.1, -0.2, 0.3);
    Eigen::Matrix<double, 6, 1> e;
    e << diag, off;
    b.inertia_com = RigidBodyInertia::inertiaFromEntries(e);
    return b;
  };
  std::string why;
  EXPECT_TRUE(body(1.0, Vec3(1, 2, 2.5)).isPhysicallyValid(&why)) << why;
  EXPECT_TRUE(body(1.0, Vec3(1, 1, 2)).isPhysicallyValid(&why)) << why;  // thin disc: equality is allowed
  EXPECT_FALSE(body(0.0, Vec3(1, 1, 1)).isPhysicallyValid(&why));
  EXPECT_NE(why.find("mass must be > 0"), std::string::npos) << why;
  EXPECT_FALSE(body(-1.0, Vec3(1, 1, 1)).isPhysicallyValid(&why));
  EXPECT_NE(why.find("mass must be > 0"), std::string::npos) << why;
  EXPECT_FALSE(body(1.0, Vec3(1, 1, -0.1)).isPhysicallyValid(&why));
  EXPECT_NE(why.find("not positive definite"), std::string::npos) << why;
  EXPECT_FALSE(body(1.0, Vec3(1, 1, 0)).isPhysicallyValid(&why));
  EXPECT_NE(why.find("not positive definite"), std::string::npos) << why;
  EXPECT_FALSE(body(1.0, Vec3(1, 1, 1), Vec3(1.5, 0, 0)).isPhysicallyValid(&why));  // diagonal > 0, not PD
  EXPECT_NE(why.find("not positive definite"), std::string::npos) << why;
  EXPECT_FALSE(body(1.0, Vec3(1, 1, 2.01)).isPhysicallyValid(&why));
  EXPECT_NE(why.find("triangle inequality"), std::string::npos) << why;
  EXPECT_TRUE(body(1.0, Vec3(1, 1, 2.01)).isPhysicallyValid(&why, 0.02)) << why;  // within the tolerance
  RigidBodyInertia asym = body(1.0, Vec3(1, 1, 1));
  asym.inertia_com(0, 1) = 0.1;
  EXPECT_FALSE(asym.isPhysicallyValid(&why));
  EXPECT_NE(why.find("symmetric"), std::string::npos) << why;
  RigidBodyInertia nan = body(1.0, Vec3(1, 1, 1));
  nan.com.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(nan.isPhysicallyValid(&why));
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;
  EXPECT_FALSE(nan.isPhysicallyValid());  // why is optional
}
