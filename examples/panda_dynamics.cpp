// The built-in Franka Panda: mass matrix, gravity and inverse dynamics at the home posture.
#include <iostream>
#include <rclrc/dynamics/dynamics.hpp>
#include <rclrc/model/model.hpp>

int main() {
  const rclrc::Model model = rclrc::Model::panda();  // build once, then const
  rclrc::Data data(model);                           // workspace, sized once
  const int n = model.dof();

  const rclrc::VectorX q = model.home;
  const rclrc::VectorX qd = rclrc::VectorX::Constant(n, 0.1), qdd = rclrc::VectorX::Zero(n);

  const Eigen::IOFormat fmt(6, 0, "  ", "\n", "  [", "]");
  std::cout << model.name << ", " << n << " joints\nq_home = " << q.transpose().format(fmt) << "\n\n";
  std::cout << "M(q_home) [kg m^2] =\n" << rclrc::crba(model, data, q).format(fmt) << "\n\n";
  std::cout << "G(q_home) [N m] =\n"
            << rclrc::gravityTorque(model, data, q).transpose().format(fmt) << "\n\n";
  // tau = M qdd + C qd + G + F(qd), with the model's friction.
  std::cout << "tau(q_home, qd = 0.1, qdd = 0) [N m] =\n"
            << rclrc::inverseDynamics(model, data, q, qd, qdd).transpose().format(fmt) << "\n";
  return 0;
}
