// Built-in robots (models/<name>.urdf + sidecar), the sidecar reader and loadRobot's dispatch.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "rclrc/control/config.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/model/loaders.hpp"

using namespace rclrc;

namespace {

const std::string kModels = std::string(RCLRC_SOURCE_DIR) + "/models/";

void expectLoadError(const std::function<void()>& f, const std::string& expected) {
  try {
    f();
    ADD_FAILURE() << "no LoadError; expected '" << expected << "'";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "rclrc_test_robots";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

}  // namespace

// Each built-in arm: DoF, limits from its URDF, home inside them, the sidecar's extras; the compiled-in text
// equals the files in models/.
TEST(BuiltinRobots, EachArmLoadsFromItsUrdfAndSidecar) {
  struct Expect {
    const char* name;
    int dof;
    const char* first_joint;
    double viscous, armature0;
    int continuous;
  };
  for (const Expect& x : {Expect{"ur5e", 6, "shoulder_pan_joint", 0.0, 0.0, 0},
                          Expect{"iiwa14", 7, "iiwa_joint_1", 0.5, 3.38176, 0},
                          Expect{"gen3", 7, "joint_1", 0.0, 0.0, 4}}) {
    SCOPED_TRACE(x.name);
    const Model m = Model::fromName(x.name);
    const Model f = loadRobot(kModels + x.name + ".yaml");
    const Model u = loadRobot(kModels + x.name + ".urdf");  // finds the sidecar beside it
    EXPECT_EQ(m.name, x.name);
    ASSERT_EQ(m.dof(), x.dof);
    EXPECT_EQ(m.joints[0].name, x.first_joint);
    EXPECT_EQ(m.linkParameters(), f.linkParameters());
    EXPECT_EQ(m.linkParameters(), u.linkParameters());
    EXPECT_EQ(m.home, f.home);
    EXPECT_EQ(m.armature, f.armature);
    EXPECT_EQ(m.controller_yaml, f.controller_yaml);
    EXPECT_FALSE(m.controller_yaml.empty());
    ASSERT_TRUE(m.limits.hasPosition() && m.limits.hasVelocity() && m.limits.hasAcceleration() &&
                m.limits.hasTorque());
    int unlimited = 0;
    for (int j = 0; j < m.dof(); ++j) {
      unlimited += std::isinf(m.limits.q_min[j]) && std::isinf(m.limits.q_max[j]);
      EXPECT_GT(m.home[j], m.limits.q_min[j]);
      EXPECT_LT(m.home[j], m.limits.q_max[j]);
      EXPECT_TRUE(std::isfinite(m.limits.qd_max[j]) && std::isfinite(m.limits.qdd_max[j]) &&
                  std::isfinite(m.limits.tau_max[j]));
      EXPECT_EQ(m.friction.viscous[j], x.viscous);  // URDF <dynamics damping>
      EXPECT_EQ(m.friction.smoothing[j], 0.01);
    }
    EXPECT_EQ(unlimited, x.continuous);  // continuous joints: unlimited revolute
    EXPECT_EQ(m.armature[0], x.armature0);
    EXPECT_EQ(m.gravity, Vec3(0, 0, -9.81));
  }
  // The iiwa's armature is Drake's gear_ratio^2 * rotor_inertia (URDF comments).
  const Model iiwa = Model::fromName("iiwa14");
  const double ratio[7] = {160, 160, 160, 160, 100, 160, 160}, rotor[7] = {1.321e-4, 1.321e-4, 1.321e-4, 1.321e-4,
                                                                          1.321e-4, 4.54e-5, 4.54e-5};
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(iiwa.armature[j], ratio[j] * ratio[j] * rotor[j], 1e-12);
  EXPECT_EQ(loadRobot("panda").linkParameters(), Model::panda().linkParameters());
  expectLoadError([] { Model::fromName("ur10"); }, "robot 'ur10': not a built-in robot (built-in: panda, ur5e, iiwa14, gen3");
}

// Published gravity torques (models' README: static Newton-Euler sum cross-checked with KDL), g = 9.81.
TEST(BuiltinRobots, GravityTorquesMatchTheDataReadme) {
  struct Case {
    const char* name;
    double q2;
    std::vector<double> g;
  };
  for (const Case& c : {Case{"ur5e", 0.0, {0, -59.756420, -18.439153, 0, 0, 0}},
                        Case{"iiwa14", 1.5707963267948966, {0, -80.578653, -0.851312, 24.216279, -0.713972, -1.199567, 0}},
                        Case{"gen3", 1.5707963267948966,
                             {-0.000173, -23.486836, 0.411748, -7.101642, 0.060262, -0.968306, 0.055927}}}) {
    SCOPED_TRACE(c.name);
    const Model m = Model::fromName(c.name);
    Data d(m);
    VectorX q = VectorX::Zero(m.dof());
    q[1] = c.q2;
    const VectorX& g = gravityTorque(m, d, q);
    for (int j = 0; j < m.dof(); ++j) EXPECT_NEAR(g[j], c.g[static_cast<std::size_t>(j)], 1e-6) << "joint " << j;
  }
}

// The UR5e sidecar's Gamma is a list in the RPNA base-parameter order: its small entries must stay on the
// estimates that act on wrist 3 alone (the study diverges otherwise, README). Guards against a reordering.
TEST(BuiltinRobots, Ur5eGammaTargetsTheWrist3Estimates) {
  const Model m = Model::fromName("ur5e");
  const BaseParameters bp = computeBaseParameters(m);
  const int n = m.dof(), N = bp.m + 3 * n;
  ControllerConfig c = ControllerConfig::paperDefaults(m, N);
  c = parseControllerConfig(m.controller_yaml, m, N, "ur5e sidecar: controller", &c);
  ASSERT_EQ(c.Gamma.rows(), N);
  EXPECT_EQ((c.Gamma - MatrixX(c.Gamma.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.0);
  int small = 0;
  for (int i = 0; i < N; ++i) {
    bool wrist3;
    if (i < bp.m) {  // a link-6-only combination names only link-6 symbols: every digit in it is a 6
      const std::string& name = bp.names[static_cast<std::size_t>(i)];
      wrist3 = name.find_first_of("0123456789") != std::string::npos &&
               name.find_first_of("012345789") == std::string::npos;
    } else {
      wrist3 = (i - bp.m) % n == n - 1;  // f_v, f_c, f_o of joint 6
    }
    SCOPED_TRACE(i < bp.m ? bp.names[static_cast<std::size_t>(i)] : "friction " + std::to_string(i));
    EXPECT_EQ(c.Gamma(i, i), wrist3 ? 2e-4 : 0.2);
    small += wrist3;
  }
  EXPECT_EQ(small, 10);  // mcx6, mcy6, J6xx - J6yy, J6zz, J6xy, J6xz, J6yz and three friction terms
}

TEST(Sidecar, OverridesAndErrors) {
  const std::string urdf_path = kModels + "ur5e.urdf";
  const std::string ok = writeTemp(
      "ok.yaml", "urdf: " + urdf_path +
                     "\nname: mine\ntip: flange\nhome: [0, -1, 1, -1, -1, 0]\nfriction: {viscous: 0.3, coulomb: [1, 2, 3, 4, 5, 6], "
                     "coulomb_smoothing: 0.02}\narmature: 0.1\ngravity: [0, 0, -9.8]\n");
  const Model m = loadRobot(ok);
  EXPECT_EQ(m.name, "mine");
  EXPECT_EQ(m.friction.viscous, VectorX::Constant(6, 0.3));
  EXPECT_EQ(m.friction.coulomb, (VectorX(6) << 1, 2, 3, 4, 5, 6).finished());
  EXPECT_EQ(m.friction.smoothing, VectorX::Constant(6, 0.02));
  EXPECT_EQ(m.armature, VectorX::Constant(6, 0.1));
  EXPECT_EQ(m.gravity.z(), -9.8);
  EXPECT_FALSE(m.limits.hasAcceleration() && std::isfinite(m.limits.qdd_max[0]));  // URDF: qdd_max = inf
  EXPECT_TRUE(m.controller_yaml.empty());
  // Flange as tip: the same dynamics as tool0, another flange frame.
  const Model tool0 = loadUrdf(urdf_path, "base_link", "tool0");
  EXPECT_EQ(m.linkParameters(), tool0.linkParameters());

  auto side = [&](const std::string& name, const std::string& body) {
    return writeTemp(name, "urdf: " + urdf_path + "\n" + body);
  };
  const std::string p1 = side("e1.yaml", "colour: red\n");
  expectLoadError([&] { loadRobot(p1); }, p1 + ": colour: unknown key");
  const std::string p2 = side("e2.yaml", "home: [0, 1]\n");
  expectLoadError([&] { loadRobot(p2); }, p2 + ": home: expected 6 numbers, got 2");
  const std::string p3 = side("e3.yaml", "armature: -1\n");
  expectLoadError([&] { loadRobot(p3); }, p3 + ": armature: must be >= 0");
  const std::string p4 = side("e4.yaml", "tip: nowhere\n");
  expectLoadError([&] { loadRobot(p4); }, urdf_path + ": tip link 'nowhere': no such link");
  const std::string p5 = side("e5.yaml", "controller: 3\n");
  expectLoadError([&] { loadRobot(p5); }, p5 + ": controller: expected a mapping");
  const std::string p6 = writeTemp("e6.yaml", "urdf: missing.urdf\n");
  expectLoadError([&] { loadSidecar(p6); }, "missing.urdf: cannot open file");
}
