// RCLRC in a 1 kHz torque loop, shaped like a libfranka or ros2_control callback: everything is allocated
// before the loop, the loop body is one noexcept Controller::step per period that returns a Status.
// The built-in simulator stands in for the robot; on a real Panda its q and q̇ come from
// franka::RobotState::q / dq and cmd.tau goes into franka::Torques (or the hardware interface's command).
#include <chrono>
#include <cmath>
#include <iostream>
#include <rclrc/control/controller.hpp>
#include <rclrc/simulation/simulator.hpp>

namespace {

// An exciting reference: two sinusoids per joint around the home posture.
void reference(const rclrc::Model& m, double t, rclrc::VectorX& q, rclrc::VectorX& qd, rclrc::VectorX& qdd) {
  for (int j = 0; j < m.dof(); ++j) {
    const double w1 = 0.9 + 0.31 * j, w2 = 2.3 + 0.17 * j, a1 = 0.4, a2 = 0.15;
    const double p1 = w1 * t + 0.4 * j, p2 = w2 * t + 1.1 * j;
    q[j] = m.home[j] + a1 * std::sin(p1) + a2 * std::sin(p2);
    qd[j] = a1 * w1 * std::cos(p1) + a2 * w2 * std::cos(p2);
    qdd[j] = -a1 * w1 * w1 * std::sin(p1) - a2 * w2 * w2 * std::sin(p2);
  }
}

}  // namespace

int main() {
  // --- set-up (may allocate, may throw) ---
  rclrc::Model model = rclrc::Model::panda();
  model.friction.smoothing =
      rclrc::VectorX::Constant(model.dof(), 0.01);  // Coulomb tanh(q̇/0.01), as the plant
  model.finalize();
  const int n = model.dof();
  const int N = rclrc::computeBaseParameters(model).m + 3 * n;
  rclrc::ControllerConfig cfg =
      rclrc::ControllerConfig::paperDefaults(model, N, rclrc::ControllerKind::Rclrc);
  cfg.tau_d = 10.0;  // a shorter excitation window than the paper's 30 s, for a short demo
  rclrc::AdaptiveController ctrl(model, cfg);

  rclrc::Simulator robot(model, rclrc::SimulatorOptions{cfg.dt, 10});
  rclrc::VectorX q(n), qd(n), q_d(n), qd_d(n), qdd_d(n);
  reference(model, 0.0, q_d, qd_d, qdd_d);
  robot.reset(q_d, qd_d);
  rclrc::Command cmd(n);
  const rclrc::VectorX W_true = ctrl.trueParameters(model);

  // --- the real-time loop: no allocation, no exception, no I/O ---
  const int steps = 20000;  // 20 s at 1 kHz
  long rejected = 0;
  double worst_us = 0.0, err_late = 0.0;
  for (int k = 0; k < steps; ++k) {
    robot.measure(q, qd);
    reference(model, k * cfg.dt, q_d, qd_d, qdd_d);
    const auto t0 = std::chrono::steady_clock::now();
    const rclrc::Status st = ctrl.step(rclrc::Measurement{q, qd}, rclrc::Reference{q_d, qd_d, qdd_d}, cmd);
    const auto t1 = std::chrono::steady_clock::now();
    // On a bad input the state is untouched and cmd.tau holds the last valid command: a real loop would
    // count this and stop the robot after a few periods in a row.
    if (st != rclrc::Status::Ok) ++rejected;
    worst_us = std::max(worst_us, std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (k >= steps - 1000) err_late = std::max(err_late, (q_d - q).norm());
    robot.step(cmd.tau);
  }

  // --- after the loop ---
  const rclrc::VectorX dW = ctrl.estimate() - W_true;
  std::cout << "20 s of RCLRC on the simulated Panda (1 kHz, tau_d = " << cfg.tau_d << " s)\n"
            << "rejected inputs: " << rejected << "\n"
            << "tracking error, max over the last second: " << err_late << " rad\n"
            << "relative parameter error: " << dW.norm() / W_true.norm() << "\n"
            << "lambda_min of the selected excitation matrix: " << ctrl.memory().sigmaE() << "\n"
            << "slowest control step: " << worst_us << " us (includes OS jitter; see the benchmarks)\n";
  return rejected == 0 && err_late < 1e-2 && dW.norm() < 0.5 * W_true.norm() ? 0 : 1;
}
