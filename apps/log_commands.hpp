#pragma once
// `rclrc identify` and `rclrc replay`: learning from measured logs (docs/identification.md).
#include <CLI/CLI.hpp>
#include <string>

#include "rclrc/identification/identify.hpp"

namespace rclrc_cli {

struct LogCommandArgs {
  std::string log, robot = "panda", out = "identify", methods = "af,ddf,idim", controller = "rclrc", config;
  std::string train = "0:0.7", validate = "0.7:1", tau_hold = "trapezoid";
  std::string qd_noise;  // identify --qd-noise: "", "auto" or a number (q̇-noise compensation)
  rclrc::IdentificationOptions id;
  double alpha = 50.0, coulomb_smoothing = -1.0;
  bool alpha_set = false, no_plots = false;
  int csv_decimation = 10;
};

struct LogCommands {
  CLI::App* identify = nullptr;
  CLI::App* replay = nullptr;
  LogCommandArgs args;
};

/// Registers both subcommands on app; `cmds` must outlive parsing.
void addLogCommands(CLI::App& app, LogCommands& cmds);
/// `model` is the robot as loaded; --coulomb-smoothing applies to a copy.
int runIdentify(const LogCommandArgs& args, const rclrc::Model& model);
int runReplay(const LogCommandArgs& args, const rclrc::Model& model);

}  // namespace rclrc_cli
