// rclrc command-line tool.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"

namespace {

rclrc::Model loadRobot(const std::string& robot) {
  if (robot == "panda") return rclrc::Model::panda();
  if (robot.size() > 5 && robot.substr(robot.size() - 5) == ".urdf")
    throw rclrc::LoadError(robot + ": a URDF needs --root and --tip; use the Python or C++ API");
  return rclrc::loadDhYaml(robot);
}

int runInfo(const std::string& robot_name) {
  const rclrc::Model model = loadRobot(robot_name);
  rclrc::Data data(model);
  const int n = model.dof();
  const rclrc::VectorX q = model.home, zero = rclrc::VectorX::Zero(n);
  std::printf("robot        %s\n", model.name.c_str());
  std::printf("DoF          %d\n", n);
  std::printf("parameters   %d link (10 per link) + %d friction\n", model.numLinkParameters(), 3 * n);
  rclrc::forwardKinematics(model, data, q);
  const auto T = rclrc::flangePose(data);
  std::printf("home q       ");
  for (int i = 0; i < n; ++i) std::printf("% .4f ", q[i]);
  std::printf("\nflange p     % .6f % .6f % .6f m (frame 0)\n", T(0, 3), T(1, 3), T(2, 3));
  rclrc::gravityTorque(model, data, q);
  std::printf("G(home)      ");
  for (int i = 0; i < n; ++i) std::printf("% .5f ", data.g[i]);
  rclrc::crba(model, data, q);
  std::printf(" N m\ndiag M(home) ");
  for (int i = 0; i < n; ++i) std::printf("% .5f ", data.M(i, i));
  std::printf("\n");
  (void)zero;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rclrc: recursive composite learning robot control"};
  app.require_subcommand(1);
  std::string robot = "panda";
  auto* info = app.add_subcommand("info", "Show a robot model: DoF, parameter counts, dynamics at home");
  info->add_option("--robot", robot, "panda or a modified-DH YAML file");
  CLI11_PARSE(app, argc, argv);
  try {
    if (*info) return runInfo(robot);
  } catch (const std::exception& e) {
    std::cerr << "rclrc: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
