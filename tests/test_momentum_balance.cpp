// The identity behind the filter (NOTES §3): d/dt(Φ1 W) − Φ2 W + Φ_G W = M q̈ + C q̇ + G along a simulated
// trajectory (RK4 plant under a PD torque; d/dt by central differences of the sampled states).
#include <gtest/gtest.h>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/regressors/regressors.hpp"
#include "rclrc/simulation/simulator.hpp"
#include "test_helpers.hpp"

using namespace rclrc;

TEST(MomentumBalance, AlongSimulatedTrajectory) {
  for (const Model& m0 : {Model::panda(), rclrc::test::randomChain(5, 12, true)}) {
    Model m = m0;
    m.friction.viscous.setZero();
    m.friction.coulomb.setZero();
    m.friction.offset.setZero();
    const int n = m.dof();
    const double dt = 1e-4;
    SimulatorOptions so;
    so.dt = dt;
    so.substeps = 2;
    Simulator sim(m, so);
    Data d(m);
    RegressorData rd(m);
    const VectorX W = m.linkParameters();
    std::vector<VectorX> qs, qds, taus;
    VectorX tau(n), qdes(n);
    for (int k = 0; k < 3000; ++k) {
      const double t = k * dt;
      for (int j = 0; j < n; ++j) qdes[j] = m.home[j] + 0.5 * std::sin(2.0 * t + j);
      tau = gravityTorque(m, d, sim.q()) + 30.0 * (qdes - sim.q()) - 3.0 * sim.qd();
      qs.push_back(sim.q());
      qds.push_back(sim.qd());
      taus.push_back(tau);
      sim.step(tau);
    }
    double worst = 0.0;
    for (std::size_t k = 1; k + 1 < qs.size(); k += 97) {
      momentumRegressors(m, rd, qs[k + 1], qds[k + 1]);
      const VectorX p1 = rd.Y1 * W;
      momentumRegressors(m, rd, qs[k - 1], qds[k - 1]);
      const VectorX p0 = rd.Y1 * W;
      momentumRegressors(m, rd, qs[k], qds[k]);
      const VectorX lhs = (p1 - p0) / (2 * dt) - rd.Y2 * W + rd.YG * W;
      // ṗ − Cᵀq̇ + G = τ: the central difference straddles the torque held over [k-1, k) and [k, k+1), so it
      // sees their mean; and M q̈ + C q̇ + G with the plant's q̈ under each torque gives the same mean.
      const VectorX rhs = 0.5 * (taus[k - 1] + taus[k]);
      const VectorX qdd0 = forwardDynamics(m, d, qs[k], qds[k], taus[k - 1]);
      const VectorX id0 = inverseDynamics(m, d, qs[k], qds[k], qdd0);
      const VectorX qdd1 = forwardDynamics(m, d, qs[k], qds[k], taus[k]);
      const VectorX id1 = inverseDynamics(m, d, qs[k], qds[k], qdd1);
      EXPECT_LT(rclrc::test::relErr(VectorX(0.5 * (id0 + id1)), rhs), 1e-10);
      worst = std::max(worst, rclrc::test::relErr(lhs, rhs));
    }
    EXPECT_LT(worst, 1e-5) << m.name;  // O(dt²) central differences at dt = 0.1 ms
  }
}
