// MuJoCo as a second plant: same model, same torque law, same RK4 sub-steps -> the same trajectory as rclrc's
// Simulator (an independent forward dynamics and integrator), with the model's smooth Coulomb friction.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_guard.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/simulation/mujoco_plant.hpp"
#include "test_helpers.hpp"

using namespace rclrc;

namespace {

/// PD plus gravity along a moving reference, in closed loop with `plant` for `steps` periods.
void run(Plant& plant, int steps, VectorX& tau_out) {
  const Model& m = plant.model();
  const int n = m.dof();
  Data d(m);
  VectorX q(n), qd(n), qr(n);
  plant.reset(m.home, VectorX::Zero(n));
  for (int k = 0; k < steps; ++k) {
    const double t = k * plant.options().dt;
    for (int j = 0; j < n; ++j) qr[j] = m.home[j] + 0.3 * std::sin(1.5 * t + j) * std::min(1.0, t);
    plant.measure(q, qd);
    tau_out = gravityTorque(m, d, q) + 40.0 * (qr - q) - 4.0 * qd;
    plant.step(tau_out);
  }
}

}  // namespace

TEST(MujocoPlant, MatchesTheBuiltInSimulatorWithFriction) {
  for (Model m : {Model::panda(), rclrc::test::randomChain(5, 21, true)}) {
    m.friction.smoothing.setConstant(0.01);
    if (m.home.size() != m.dof()) m.home = VectorX::Zero(m.dof());
    SimulatorOptions o;
    o.substeps = 10;
    Simulator a(m, o);
    MujocoPlant b(m, o);
    VectorX tau;
    run(a, 1500, tau);
    run(b, 1500, tau);
    EXPECT_LT((a.q() - b.q()).cwiseAbs().maxCoeff(), 1e-8) << m.name;
    EXPECT_LT((a.qd() - b.qd()).cwiseAbs().maxCoeff(), 1e-7) << m.name;
    EXPECT_GT((a.q() - m.home).cwiseAbs().maxCoeff(), 0.05);  // it moved
    EXPECT_NEAR(b.time(), 1.5, 1e-12);
    EXPECT_GT(b.realTimeFactor(), 0.0);
  }
}

TEST(MujocoPlant, FrictionIsApplied) {
  // Without the friction hook the two plants would part: check that they do when the friction differs.
  Model m = Model::panda();
  m.friction.smoothing.setConstant(0.01);
  Model frictionless = m;
  frictionless.friction.viscous.setZero();
  frictionless.friction.coulomb.setZero();
  frictionless.friction.offset.setZero();
  SimulatorOptions o;
  o.substeps = 10;
  MujocoPlant a(m, o), b(frictionless, o);
  VectorX tau;
  run(a, 500, tau);
  run(b, 500, tau);
  EXPECT_GT((a.q() - b.q()).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(MujocoPlant, StepNoAlloc) {
  Model m = Model::panda();
  m.friction.smoothing.setConstant(0.01);
  MujocoPlant p(m, SimulatorOptions{});
  Data d(m);
  const VectorX tau = gravityTorque(m, d, m.home);
  VectorX q(7), qd(7);
  p.step(tau);
  rclrc::test::AllocGuard guard;
  for (int k = 0; k < 200; ++k) {
    p.step(tau);
    p.measure(q, qd);
  }
  EXPECT_EQ(guard.count(), 0);
}
