// Plant friction with a Stribeck peak (FrictionModel::stribeck): the formula, and that no Stribeck term gives the
// linear model bit for bit (the controllers' regressor never has it).
#include <gtest/gtest.h>

#include <cmath>

#include "rclrc/dynamics/dynamics.hpp"

namespace rclrc {
namespace {

TEST(PlantFriction, StribeckPeakAddsToTheCoulombAmplitude) {
  Model m = Model::panda();
  m.friction.smoothing.setConstant(0.01);
  Data d(m);
  const int n = m.dof();
  VectorX qd(n);
  for (int j = 0; j < n; ++j) qd[j] = -0.2 + 0.07 * j;
  const VectorX linear = frictionTorque(m, d, qd);
  for (int j = 0; j < n; ++j)
    EXPECT_EQ(linear[j], m.friction.viscous[j] * qd[j] + m.friction.coulomb[j] * std::tanh(qd[j] / 0.01) +
                             m.friction.offset[j]);
  m.friction.stribeck = 0.5 * m.friction.coulomb;  // f_s = 1.5 f_c
  m.friction.stribeck_velocity = 0.05;
  m.finalize();
  const VectorX st = frictionTorque(m, d, qd);
  for (int j = 0; j < n; ++j) {
    const double peak = 0.5 * m.friction.coulomb[j] * std::exp(-std::pow(qd[j] / 0.05, 2));
    EXPECT_NEAR(st[j] - linear[j], peak * std::tanh(qd[j] / 0.01), 1e-15);
  }
  m.friction.stribeck = VectorX::Zero(3);
  EXPECT_THROW(m.finalize(), std::invalid_argument);
}

}  // namespace
}  // namespace rclrc
