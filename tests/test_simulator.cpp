// Plant simulator: RK4 order, sub-step convergence with smooth Coulomb friction, noise, no allocation.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <new>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/simulation/simulator.hpp"
#include "alloc_guard.hpp"
#include "test_helpers.hpp"

using namespace rclrc;


namespace {

Model smoothPanda(double eps) {
  Model m = Model::panda();
  m.friction.smoothing.setConstant(m.dof(), eps);
  return m;
}

// Final state after `periods` control periods of a fixed torque (smooth autonomous ODE).
VectorX runConstantTorque(const Model& m, double dt, int substeps, int periods) {
  SimulatorOptions o;
  o.dt = dt;
  o.substeps = substeps;
  Simulator sim(m, o);
  Data d(m);
  const VectorX tau = gravityTorque(m, d, m.home) + VectorX::LinSpaced(m.dof(), 2.0, -1.0);
  for (int k = 0; k < periods; ++k) sim.step(tau);
  VectorX x(2 * m.dof());
  x << sim.q(), sim.qd();
  return x;
}

// PD plus gravity (paper-like gains) along q_d = home + 0.3 sin(1.5 t + j) that stops at 0.6 s and holds, so
// the last 0.4 s is a stick phase inside the stiff linear region of tanh(q̇/eps); 1 s at 1 ms.
VectorX runPdTracking(const Model& m, int substeps) {
  SimulatorOptions o;
  o.substeps = substeps;
  Simulator sim(m, o);
  Data d(m);
  const int n = m.dof();
  VectorX kd(n), qd_ref(n), q_ref(n), tau(n);
  for (int j = 0; j < n; ++j) kd[j] = j < 4 ? 20.0 : (j < 6 ? 8.0 : 5.0);
  const VectorX kp = 10.0 * kd;
  for (int k = 0; k < 1000; ++k) {
    const double t = std::min(sim.time(), 0.6);
    for (int j = 0; j < n; ++j) {
      q_ref[j] = m.home[j] + 0.3 * std::sin(1.5 * t + j);
      qd_ref[j] = sim.time() < 0.6 ? 0.45 * std::cos(1.5 * t + j) : 0.0;
    }
    tau =
        gravityTorque(m, d, sim.q()) + kp.cwiseProduct(q_ref - sim.q()) + kd.cwiseProduct(qd_ref - sim.qd());
    sim.step(tau);
  }
  VectorX x(2 * n);
  x << sim.q(), sim.qd();
  return x;
}

}  // namespace

TEST(Simulator, Rk4GlobalErrorIsFourthOrder) {
  // Smooth plant (tanh Coulomb, eps = 0.5) and coarse periods so the error is far above rounding.
  for (const Model& m : {smoothPanda(0.5), [] {
                           Model r = test::randomChain(5, 21);
                           r.friction.coulomb.setZero(5);  // smooth right-hand side
                           r.finalize();
                           return r;
                         }()}) {
    const double dt = m.name == "panda" ? 0.004 : 0.01;
    const VectorX ref = runConstantTorque(m, dt, 128, 10);
    double prev = 0.0;
    for (int s : {2, 4, 8}) {
      const double err = (runConstantTorque(m, dt, s, 10) - ref).lpNorm<Eigen::Infinity>();
      std::printf("[%s] substeps %d (h = %.4g s): error %.3e\n", m.name.c_str(), s, dt / s, err);
      if (prev > 0.0) {
        std::printf("    ratio %.2f\n", prev / err);
        EXPECT_GE(prev / err, 12.0);
      }
      prev = err;
    }
  }
}

TEST(Simulator, SubstepConvergenceWithSmoothCoulomb) {
  const Model m = smoothPanda(0.01);
  int chosen = -1;
  std::map<int, VectorX> x_of;
  for (int s : {2, 5, 8, 10, 20, 40, 80, 160}) x_of[s] = runPdTracking(m, s);
  for (int s : {2, 5, 10, 20, 40}) {
    const VectorX &x = x_of[s], &x4 = x_of[4 * s];
    const double diff = (x - x4).head(7).lpNorm<Eigen::Infinity>();
    std::printf("substeps %2d (h = %.3g ms): |q - q_4x|inf = %.3e rad, |qd - qd_4x|inf = %.3e rad/s\n", s,
                1.0 / s, diff, (x - x4).tail(7).lpNorm<Eigen::Infinity>());
    if (chosen < 0 && diff <= 1e-9) chosen = s;
  }
  EXPECT_EQ(chosen, kRecommendedSubsteps);
  EXPECT_EQ(Simulator::recommendedSubsteps(), kRecommendedSubsteps);
  EXPECT_EQ(SimulatorOptions{}.substeps, kRecommendedSubsteps);
}

TEST(Simulator, StepAndMeasureDoNotAllocateAndTimeAdvances) {
  const Model m = smoothPanda(0.01);
  SimulatorOptions o;
  o.noise_q = 1e-4;
  o.noise_qd = 1e-3;
  Simulator sim(m, o);
  Data d(m);
  const VectorX tau = gravityTorque(m, d, m.home);
  VectorX q(7), qd(7), qdd(7);
  {
    rclrc::test::AllocGuard guard;
    for (int k = 0; k < 50; ++k) {
      sim.step(tau);
      sim.measure(q, qd);
      sim.acceleration(tau, qdd);
    }
    EXPECT_EQ(guard.count(), 0);
  }
  EXPECT_EQ(sim.steps(), 50);
  EXPECT_NEAR(sim.time(), 0.05, 1e-15);
  EXPECT_GT(sim.wallSeconds(), 0.0);
  EXPECT_GT(sim.realTimeFactor(), 0.0);
  // Gravity-compensated at rest: only the friction offsets drive it.
  EXPECT_LT((sim.q() - m.home).norm(), 0.05);
}

TEST(Simulator, MeasurementNoiseStatisticsAndSeed) {
  const Model m = smoothPanda(0.01);
  SimulatorOptions o;
  o.noise_q = 2e-3;
  o.noise_qd = 5e-2;
  o.seed = 7;
  Simulator a(m, o), b(m, o);
  VectorX q(7), qd(7), q2(7), qd2(7);
  double s1 = 0.0, s2 = 0.0, v1 = 0.0, v2 = 0.0;
  const int N = 20000;
  for (int k = 0; k < N; ++k) {
    a.measure(q, qd);
    b.measure(q2, qd2);
    ASSERT_EQ(q, q2);  // same seed, same stream
    s1 += (q - m.home).sum();
    v1 += (q - m.home).squaredNorm();
    s2 += qd.sum();
    v2 += qd.squaredNorm();
  }
  const double cnt = 7.0 * N;
  EXPECT_NEAR(s1 / cnt, 0.0, 4.0 * 2e-3 / std::sqrt(cnt));
  EXPECT_NEAR(std::sqrt(v1 / cnt), 2e-3, 2e-3 * 0.02);
  EXPECT_NEAR(s2 / cnt, 0.0, 4.0 * 5e-2 / std::sqrt(cnt));
  EXPECT_NEAR(std::sqrt(v2 / cnt), 5e-2, 5e-2 * 0.02);
  // Without noise, measure() is the true state.
  Simulator c(m);
  c.measure(q, qd);
  EXPECT_EQ(q, m.home);
  EXPECT_EQ(qd, VectorX::Zero(7));
}

TEST(Simulator, RejectsBadOptionsAndSizes) {
  SimulatorOptions o;
  o.substeps = 0;
  EXPECT_THROW(Simulator(Model::panda(), o), std::invalid_argument);
  o = {};
  o.dt = 0.0;
  EXPECT_THROW(Simulator(Model::panda(), o), std::invalid_argument);
  Simulator sim(Model::panda());
  try {
    sim.reset(VectorX::Zero(6), VectorX::Zero(7));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 7"), std::string::npos);
  }
  EXPECT_EQ(sim.q(), Model::panda().home);  // unchanged after the rejected reset
}
