// rclrc command-line tool.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"
#include "log_commands.hpp"
#include "sweep.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/simulation/study.hpp"
#include "plotter.hpp"

#include <filesystem>
#include <sstream>
#include <unistd.h>

namespace {

// Exit statuses of `rclrc reproduce` after the outputs are written (1: an error, nothing trustworthy written).
constexpr int kExitDiverged = 2;    // a controller's run diverged
constexpr int kExitPlotFailed = 3;  // the figures failed

// A table cell: "-" for a value not reached or not finite (NaN in ControllerResult, null in the JSON).
std::string cell(double x, bool microseconds = false) {
  if (!std::isfinite(x)) return "-";
  char buf[32];
  if (microseconds) std::snprintf(buf, sizeof buf, "%.2fus", x);
  else std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

int runInfo(const std::string& robot_name) {
  const rclrc::Model model = rclrc::loadRobot(robot_name);
  rclrc::Data data(model);
  const int n = model.dof();
  const rclrc::VectorX q = model.home;
  std::printf("robot        %s\n", model.name.c_str());
  std::printf("DoF          %d\n", n);
  std::printf("parameters   %d link (10 per link) + %d friction\n", model.numLinkParameters(), 3 * n);
  const int m_rpna = rclrc::computeBaseParameters(model).m;
  const int m_qr = rclrc::computeBaseParameters(model, rclrc::BaseParameterMethod::Qr).m;
  std::printf("base         m = %d (RPNA), %d (QR), N = m + 3n = %d; rank tolerance %g relative\n", m_rpna, m_qr,
              m_rpna + 3 * n, rclrc::kBaseParameterTolerance);
  {  // The rank decision: relative singular values of the stacked regressor around the cut.
    const rclrc::VectorX sv = rclrc::stackedRegressorSingularValues(model);
    std::printf("sigma/sigma_max of the stacked regressor, indices %d..%d (cut after %d):\n            ",
                std::max(1, m_rpna - 2), std::min<int>(static_cast<int>(sv.size()), m_rpna + 3), m_rpna);
    for (int k = std::max(0, m_rpna - 3); k < std::min<int>(static_cast<int>(sv.size()), m_rpna + 3); ++k)
      std::printf(" %s%.3g", k == m_rpna ? "| " : "", sv[k] / sv[0]);
    std::printf("\n");
  }
  if (model.hasArmature()) {
    std::printf("armature    ");
    for (int i = 0; i < n; ++i) std::printf(" %.5g", model.armature[i]);
    std::printf(" kg m^2\n");
  }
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
  return 0;
}

int runReproduce(const std::string& robot_name, rclrc::StudyConfig cfg, const std::string& out, bool plots) {
  const rclrc::Model model = rclrc::loadRobot(robot_name);
  cfg.progress = isatty(STDERR_FILENO) != 0;
  std::printf("rclrc reproduce: %s, controllers", model.name.c_str());
  for (const auto& c : cfg.controllers) std::printf(" %s", c.c_str());
  std::printf(", %.0f s at 1 kHz, plant %s, RK4 x%d, Coulomb tanh(qd/%g)%s\n", cfg.duration, cfg.plant.c_str(), cfg.substeps,
              cfg.coulomb_smoothing, cfg.regressor_exact_sign ? ", regressor sign(qd)" : "");
  // The plotting child is started now and imports matplotlib while the study runs (0.4-0.5 s that would otherwise
  // follow it, issue #12); it draws only after the go-ahead, which a failed or diverged study never gives.
  const rclrc_cli::Plotter plotter = plots ? rclrc_cli::startPlotter("plot_study.py", out) : rclrc_cli::Plotter{};
  const rclrc::StudyResult r = rclrc::runStudy(model, cfg, out);
  std::printf("Task 1: lambda_min(Theta) = %.4g, cond = %.3g (ideal trajectory, 30 s); designed in %.2f s\n",
              r.task1_lambda_min, r.task1_cond, r.design_s);
  std::printf("%-11s %10s %10s %10s %10s %10s %10s %11s %9s %9s\n", "controller", "link@30", "link@100",
              "link@150", "fric@100", "rms T1", "rms T2", "resid max", "step med", "step p99");
  for (const auto& c : r.controllers)
    std::printf("%-11s %10s %10s %10s %10s %10s %10s %11s %9s %9s\n", c.name.c_str(), cell(c.link_error_rel[0]).c_str(),
                cell(c.link_error_rel[1]).c_str(), cell(c.link_error_rel[2]).c_str(), cell(c.fric_error_rel[1]).c_str(),
                cell(c.task1_rms_error).c_str(), cell(c.task2_rms_error).c_str(),
                cell(c.identity_residual_max).c_str(), cell(c.step_us_median, true).c_str(),
                cell(c.step_us_p99, true).c_str());
  for (const auto& c : r.controllers)
    std::printf("%-11s max |tau|/tau_max %.3f, max |q - mid|/half-range %.3f\n", c.name.c_str(), c.max_torque_ratio,
                c.max_joint_ratio);
  for (const auto& c : r.controllers)
    std::printf("%-11s simulated %.0f s in %.1f s wall: real-time factor %.1f\n", c.name.c_str(), cfg.duration,
                c.wall_s, c.wall_s > 0 ? cfg.duration / c.wall_s : 0.0);
  std::printf("wall %.1f s; wrote %s/summary.json and %s/<controller>.csv\n", r.wall_s, out.c_str(), out.c_str());
  bool diverged = false;
  for (const auto& c : r.controllers)
    if (!c.finite) {
      std::fprintf(stderr, "rclrc: %s diverged at t = %.3f s (%s); its numbers after that are null in summary.json\n",
                   c.name.c_str(), c.diverged_at, c.stopped_by);
      diverged = true;
    }
  if (diverged) return kExitDiverged;  // no figures of a diverged run
  if (plots) {
    if (plotter.script.empty()) {
      std::printf("plot script not found: figures skipped\n");
    } else {
      if (!plotter.child) throw std::runtime_error(plotter.error);
      std::fflush(stdout);
      const int status = plotter.child->release();
      if (status != 0) {
        std::fprintf(stderr, "rclrc: plotting failed (%s exited with status %d; it needs /usr/bin/python3 with "
                     "matplotlib): no figures made\n", plotter.script.c_str(), status);
        return kExitPlotFailed;
      }
      std::printf("figures: %s/fig2_trajectories.png, %s/fig3_comparison.png\n", out.c_str(), out.c_str());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rclrc: recursive composite learning robot control"};
  app.require_subcommand(1);
  std::string robot = "panda";
  auto* info = app.add_subcommand("info", "Show a robot model: DoF, parameter counts, dynamics at home");
  const char* robot_help = "panda, ur5e, iiwa14, gen3, FILE.urdf (FILE.yaml beside it is its sidecar), a sidecar YAML or a modified-DH YAML";
  info->add_option("--robot", robot, robot_help)->capture_default_str();
  auto* rep = app.add_subcommand("reproduce", "Run the paper's simulation study (section VI) and write CSV, JSON, PNG");
  rclrc::StudyConfig cfg;
  std::string out = "results", controllers = "rclrc,clrc";
  bool no_plots = false;
  rep->add_option("--out", out, "output directory")->capture_default_str();
  rep->add_option("--controllers", controllers, "comma-separated: rclrc, clrc, slotine_li, carc")->capture_default_str();
  rep->add_option("--duration", cfg.duration, "simulated time [s]")->capture_default_str();  // ranges: validateStudyConfig
  rep->add_option("--robot", robot, robot_help)->capture_default_str();
  rep->add_option("--config", cfg.config_path, "controller YAML (over the paper's defaults)");
  rep->add_option("--seed", cfg.seed, "seed of the Task 1 design and of the noise")->capture_default_str();
  rep->add_option("--noise-seed", cfg.noise_seed, "seed of the measurement noise alone (default: --seed)");
  rep->add_option("--plant", cfg.plant, "rk4 (rclrc's RK4 plant) or mujoco (MuJoCo 2.2)")->capture_default_str();
  rep->add_option("--substeps", cfg.substeps, "RK4 sub-steps per 1 ms")->capture_default_str();  // ranges: validateStudyConfig
  rep->add_option("--coulomb-smoothing", cfg.coulomb_smoothing, "plant Coulomb tanh width [rad/s], >= 0 (0: exact sign)")->capture_default_str();
  rep->add_flag("--regressor-exact-sign", cfg.regressor_exact_sign, "variant: controllers use sign(qd) in the regressor");
  rep->add_option("--noise-qd", cfg.noise_qd, "std dev of velocity measurement noise [rad/s]");
  rep->add_option("--noise-q", cfg.noise_q, "std dev of position measurement noise [rad]");
  rep->add_option("--candidates", cfg.candidates, "Task 1 candidates")->capture_default_str();
  rep->add_option("--csv-decimation", cfg.csv_decimation, "one CSV row every N steps")->capture_default_str();
  rep->add_option("--stribeck", cfg.stribeck_ratio,
                  "plant only: Stribeck peak f_s = S f_c (S > 1; the controllers' friction stays linear)")
      ->check(CLI::PositiveNumber);
  rep->add_option("--stribeck-velocity", cfg.stribeck_velocity, "Stribeck velocity v_s [rad/s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  rep->add_option("--tau-scale", cfg.tau_scale, "the controllers' torque limits: the model's tau_max times S")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  std::vector<double> payload;
  rep->add_option(
         "--payload", payload,
         "M,CX,CY,CZ: at --payload-time the plant's last link gains M kg at (CX, CY, CZ) m in its frame; "
         "Task 1 runs again from then, then a hold (docs/payload.md)")
      ->delimiter(',')
      ->expected(4);
  rep->add_option("--payload-time", cfg.payload_time,
                  "T_C [s]: when the payload is attached (with --payload)");
  rep->add_flag("--no-plots", no_plots, "skip the matplotlib figures");
  rclrc_cli::LogCommands logs;
  rclrc_cli::addLogCommands(app, logs);
  rclrc_cli::SweepCommand sweep;
  rclrc_cli::addSweepCommand(app, sweep);
  CLI11_PARSE(app, argc, argv);
  try {
    if (*info) return runInfo(robot);
    if (*logs.identify) return rclrc_cli::runIdentify(logs.args, rclrc::loadRobot(logs.args.robot));
    if (*logs.replay) return rclrc_cli::runReplay(logs.args, rclrc::loadRobot(logs.args.robot));
    if (*sweep.sweep) return rclrc_cli::runSweep(sweep.args, argv[0]);
    if (*rep) {
      cfg.controllers.clear();
      std::stringstream ss(controllers);
      for (std::string c; std::getline(ss, c, ',');) if (!c.empty()) cfg.controllers.push_back(c);
      if (!payload.empty())
        cfg.payload_mass = payload[0], cfg.payload_com = rclrc::Vec3(payload[1], payload[2], payload[3]);
      return runReproduce(robot, cfg, out, !no_plots);
    }
  } catch (const rclrc::LoadError& e) {  // names its file, field or line already
    std::cerr << "rclrc: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    // Errors after loading (base parameters, trajectory design, the study) name the robot they came from.
    const std::string& spec = *logs.identify || *logs.replay ? logs.args.robot : robot;
    if (*sweep.sweep || spec.empty()) std::cerr << "rclrc: " << e.what() << "\n";
    else std::cerr << "rclrc: --robot " << spec << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
