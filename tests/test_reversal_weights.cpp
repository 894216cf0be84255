// Row weights of the learning data near velocity reversals (ReversalWeights, docs/robustness.md): the
// filtered indicator against its closed form, the weights' order near reversals, the controller's memory
// against Σ T Φ_fᵀ D Φ_f summed independently, and the real-time contract with the weights on (no allocation,
// a rejected input changes nothing, reset, determinism), and the configuration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "alloc_guard.hpp"
#include "rclrc/control/config.hpp"
#include "rclrc/control/controller.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/learning/qd_noise_estimator.hpp"
#include "rclrc/learning/reversal_weights.hpp"
#include "rclrc/model/loaders.hpp"
#include "test_helpers.hpp"

namespace rclrc {
namespace {

using test::bitEqual;
using test::Replay;

// Order 2, indicator 1 for the first sample (q̇ = 0) and 0 after it (q̇ far from zero): the stages are
// z1_k = β^k and z2_k = β^k (1 + k g) (z2 takes z1's new value), so w_k = (1 − β^k (1 + k g))^p.
TEST(ReversalWeights, StepResponseMatchesClosedForm) {
  const double alpha = 10.0, T = 1e-3, p = 3.0, v0 = 0.03;
  const double beta = std::exp(-alpha * T), g = 1.0 - beta;
  ReversalWeights w(alpha, T, 2, v0, p, 2);
  VectorX qd = VectorX::Zero(2);
  w.prepare(qd, T);
  EXPECT_EQ(w.rootWeights()[0], 0.0);  // a reversal with no history: the row does not count
  w.commit();
  qd << 5.0, -5.0;  // exp(−(5/0.03)²) is 0 in double
  for (int k = 1; k <= 2000; ++k) {
    w.prepare(qd, T);
    w.commit();
    const double z2 = std::pow(beta, k) * (1.0 + k * g);
    const double expect = std::pow(1.0 - z2, 0.5 * p);
    ASSERT_NEAR(w.rootWeights()[0], expect, 1e-12) << k;
    ASSERT_EQ(w.rootWeights()[0], w.rootWeights()[1]) << k;  // the sign of q̇ does not matter
    ASSERT_NEAR(w.share()[0], z2, 1e-12) << k;
  }
  EXPECT_GT(w.rootWeights()[0], 1.0 - 1e-6);  // 2 s after the reversal the row counts in full

  // Order 1: z_k = β^k.
  ReversalWeights w1(alpha, T, 1, v0, 2.0, 1);
  VectorX q1 = VectorX::Zero(1);
  w1.prepare(q1, T);
  w1.commit();
  q1[0] = 1.0;
  for (int k = 1; k <= 100; ++k) {
    w1.prepare(q1, T);
    w1.commit();
    ASSERT_NEAR(w1.rootWeights()[0], 1.0 - std::pow(beta, k), 1e-12) << k;
  }
}

TEST(ReversalWeights, PrepareLeavesTheCommittedStateAndResetForgets) {
  ReversalWeights w(10.0, 1e-3, 2, 0.03, 3.0, 3);
  VectorX qd(3);
  qd << 0.01, -0.2, 0.0;
  for (int k = 0; k < 50; ++k) {
    w.prepare(qd, 1e-3);
    w.commit();
  }
  const VectorX z = w.share(), r = w.rootWeights();
  VectorX other(3);
  other << 1.0, 0.0, -0.02;
  w.prepare(other, 1e-3);  // a prepared sample that is never committed
  EXPECT_TRUE((w.share() - z).isZero(0.0));
  w.prepare(qd, 1e-3);
  w.commit();
  ReversalWeights fresh(10.0, 1e-3, 2, 0.03, 3.0, 3);
  for (int k = 0; k < 51; ++k) {
    fresh.prepare(qd, 1e-3);
    fresh.commit();
  }
  EXPECT_TRUE((w.share() - fresh.share()).isZero(0.0));
  EXPECT_TRUE((w.rootWeights() - fresh.rootWeights()).isZero(0.0));
  w.reset();
  ReversalWeights again(10.0, 1e-3, 2, 0.03, 3.0, 3);
  w.prepare(other, 1e-3);
  again.prepare(other, 1e-3);
  EXPECT_TRUE((w.rootWeights() - again.rootWeights()).isZero(0.0));
  // Weights lie in [0, 1] for any speeds.
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0.0, 0.05);
  for (int k = 0; k < 2000; ++k) {
    for (int j = 0; j < 3; ++j) other[j] = nd(rng);
    w.prepare(other, 1e-3);
    w.commit();
    ASSERT_TRUE((w.rootWeights().array() >= 0.0).all() && (w.rootWeights().array() <= 1.0).all()) << k;
  }
}

// Near a reversal the row counts less: the joint at speed keeps its full weight, the one at rest almost none.
TEST(ReversalWeights, SlowJointsCountLess) {
  const int n = 4;
  ReversalWeights w(10.0, 1e-3, 2, 0.05, 3.0, n);
  VectorX qd(n);
  qd << 0.0, 0.02, 0.5, -0.04;
  for (int k = 0; k < 30; ++k) {
    w.prepare(qd, 1e-3);
    w.commit();
  }
  EXPECT_GT(w.rootWeights()[2], 0.999);
  EXPECT_LT(w.rootWeights()[0], 0.01);
  EXPECT_LT(w.rootWeights()[0], w.rootWeights()[1]);  // 0.02 is nearer the reversal than 0.04
  EXPECT_LT(w.rootWeights()[1], w.rootWeights()[3]);
  EXPECT_FALSE(w.unit());
}

TEST(ReversalWeights, BadArgumentsThrow) {
  EXPECT_THROW(ReversalWeights(10.0, 1e-3, 3, 0.03, 3.0, 2), std::invalid_argument);
  EXPECT_THROW(ReversalWeights(10.0, 1e-3, 2, 0.0, 3.0, 2), std::invalid_argument);
  EXPECT_THROW(ReversalWeights(10.0, 1e-3, 2, 0.03, -1.0, 2), std::invalid_argument);
  EXPECT_THROW(ReversalWeights(10.0, 1e-3, 2, std::nan(""), 3.0, 2), std::invalid_argument);
  EXPECT_THROW(ReversalWeights(10.0, 1e-3, 2, 0.03, 3.0, 0), std::invalid_argument);
}

// The message a YAML config's load throws ("no error" if it loads).
std::string configError(const Model& m, int N, const std::string& yaml) {
  try {
    parseControllerConfig(yaml, m, N, "cfg.yaml");
  } catch (const std::exception& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

ControllerConfig weightedConfig(const Model& m, ControllerKind kind) {
  ControllerConfig c = ControllerConfig::paperDefaults(m, computeBaseParameters(m).m + 3 * m.dof(), kind);
  c.tau_d = 4.0;  // the window fills and slides within the test
  c.reversal_weight_speed = 0.05;
  c.joint_weights_auto = false;  // the reversal weights alone (jointWeightedConfig adds the per-joint ones)
  return c;
}

class WeightedKinds : public ::testing::TestWithParam<ControllerKind> {};

// Steps `ctrl` through 3 s of the replay (inside a 4 s window: no block has left it) and sums Σ T Φ_fᵀ D Φ_f,
// Σ T Φ_fᵀ Φ_f and Σ T Φ_fᵀ D τ_f from its filtered samples, D = diag(weights(q̇)) of each sample.
struct Sums {
  MatrixX theta, theta_unweighted;
  VectorX n;
};
template <class Weights>
Sums weightedSums(const Model& m, const ControllerConfig& cfg, AdaptiveController& ctrl, Weights weights) {
  const int n = m.dof(), N = ctrl.numParameters();
  Sums s{MatrixX::Zero(N, N), MatrixX::Zero(N, N), VectorX::Zero(N)};
  Replay r(m);
  Command cmd(n);
  for (int k = 0; k < 3000; ++k) {
    r.at(k);
    EXPECT_EQ(ctrl.step(Measurement{r.q, r.qd}, Reference{r.q_d, r.qd_d, r.qdd_d}, cmd), Status::Ok) << k;
    const VectorX d = weights(r.qd);
    const MatrixX& P = ctrl.filteredRegressor();
    s.theta.noalias() += cfg.dt * P.transpose() * d.asDiagonal() * P;
    s.theta_unweighted.noalias() += cfg.dt * P.transpose() * P;
    s.n.noalias() += cfg.dt * P.transpose() * d.asDiagonal() * ctrl.filteredTorque();
  }
  return s;
}

// The memory's Θ and N are Σ T Φ_fᵀ D Φ_f and Σ T Φ_fᵀ D τ_f over the window, D from an independent run of the
// weights on the same speeds; the weights are not trivial along the way (rows near reversals count less).
TEST_P(WeightedKinds, MemoryHoldsTheWeightedSums) {
  const Model m = test::smoothPanda();
  const int n = m.dof();
  const ControllerConfig cfg = weightedConfig(m, GetParam());
  AdaptiveController ctrl(m, cfg);
  ASSERT_NE(ctrl.reversalWeights(), nullptr);
  ReversalWeights w(cfg.alpha, cfg.dt, cfg.filter_order, cfg.reversal_weight_speed, cfg.reversal_weight_power, n);
  double smallest = 1.0;
  const Sums sums = weightedSums(m, cfg, ctrl, [&](const VectorX& qd) {
    w.prepare(qd, cfg.dt);
    w.commit();
    const VectorX d = w.rootWeights().cwiseAbs2();
    smallest = std::min(smallest, d.minCoeff());
    return d;
  });
  const MatrixX& Th = sums.theta;
  const MatrixX& ThU = sums.theta_unweighted;
  const VectorX& Nv = sums.n;
  EXPECT_LT(smallest, 0.5);  // some rows count less than half
  const double scale = Th.cwiseAbs().maxCoeff();
  EXPECT_LE((ctrl.memory().theta() - Th).cwiseAbs().maxCoeff(), 1e-10 * scale);
  EXPECT_LE((ctrl.memory().n() - Nv).cwiseAbs().maxCoeff(), 1e-10 * Nv.cwiseAbs().maxCoeff());
  EXPECT_GT((ctrl.memory().theta() - ThU).cwiseAbs().maxCoeff(), 1e-3 * scale);  // and it is not unweighted
  EXPECT_TRUE(ctrl.reversalWeights()->rootWeights().isApprox(w.rootWeights(), 0.0));
}

void noAllocRejectedInputAndReset(const Model& m, const ControllerConfig& cfg) {
  const int n = m.dof();
  AdaptiveController a(m, cfg), ref(m, cfg);
  Replay r(m);
  Command ca(n), cr(n);
  int k = 0;
  auto valid = [&](int steps) {
    for (int i = 0; i < steps; ++i, ++k) {
      r.at(k);
      ASSERT_EQ(a.step(Measurement{r.q, r.qd}, Reference{r.q_d, r.qd_d, r.qdd_d}, ca), Status::Ok);
      ASSERT_EQ(ref.step(Measurement{r.q, r.qd}, Reference{r.q_d, r.qd_d, r.qdd_d}, cr), Status::Ok);
      ASSERT_TRUE(bitEqual(ca.tau, cr.tau)) << "step " << k;
      ASSERT_TRUE(bitEqual(a.estimate(), ref.estimate())) << "step " << k;
    }
  };
  valid(1000);
  long allocations = 0;
  bool rejected = true;
  VectorX share = a.reversalWeights()->share(), bad = r.qd;  // sized before the guard
  VectorX sigma = VectorX::Zero(n);
  MatrixX theta = a.memory().theta();
  {
    test::AllocGuard guard;
    for (int round = 0; round < 8; ++round) {
      // A q̇ with a NaN, and one beyond qd_bound: refused, and the weights' state is what it was.
      share = a.reversalWeights()->share();
      theta = a.memory().theta();
      if (a.qdNoiseEstimator()) sigma = a.qdNoiseEstimator()->sigma();
      r.at(k);
      bad = r.qd;
      bad[round % n] = round % 2 ? std::numeric_limits<double>::quiet_NaN() : 1e6;
      const Status st = a.step(Measurement{r.q, bad}, Reference{r.q_d, r.qd_d, r.qdd_d}, ca);
      rejected = rejected && (st == Status::NonFinite || st == Status::OutOfRange) &&
                 bitEqual(a.reversalWeights()->share(), share) && bitEqual(a.memory().theta(), theta) &&
                 (!a.qdNoiseEstimator() || bitEqual(a.qdNoiseEstimator()->sigma(), sigma));
      valid(400);  // then every output bit for bit that of a controller that never saw it
    }
    allocations = guard.count();
  }
  EXPECT_TRUE(rejected);
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(a.memory().selectionVersion(), 0);
  // reset(): the weights forget too, so the controller behaves as a new one.
  a.reset();
  AdaptiveController fresh(m, cfg);
  Command cf(n);
  for (int i = 0; i < 500; ++i) {
    r.at(i);
    a.step(Measurement{r.q, r.qd}, Reference{r.q_d, r.qd_d, r.qdd_d}, ca);
    fresh.step(Measurement{r.q, r.qd}, Reference{r.q_d, r.qd_d, r.qdd_d}, cf);
  }
  EXPECT_TRUE(bitEqual(ca.tau, cf.tau));
  EXPECT_TRUE(bitEqual(a.estimate(), fresh.estimate()));
}

TEST_P(WeightedKinds, NoAllocRejectedInputAndReset) {
  const Model m = test::smoothPanda();
  noAllocRejectedInputAndReset(m, weightedConfig(m, GetParam()));
}

TEST_P(WeightedKinds, NoAllocRejectedInputAndResetAutoSpeed) {  // v_0 = k σ̂: the estimator's state too
  const Model m = test::smoothPanda();
  ControllerConfig cfg = weightedConfig(m, GetParam());
  cfg.reversal_weight_speed = 0.0;
  cfg.reversal_weight_speed_auto = true;
  ASSERT_NE(AdaptiveController(m, cfg).qdNoiseEstimator(), nullptr);
  noAllocRejectedInputAndReset(m, cfg);
}

INSTANTIATE_TEST_SUITE_P(Kinds, WeightedKinds, ::testing::Values(ControllerKind::Rclrc, ControllerKind::Clrc),
                         [](const auto& param_info) { return std::string(toString(param_info.param)); });

// Per-joint speeds: a constant vector gives the scalar speed's bits; a speed of 0 is the limit v_0 → 0 (the
// indicator 1 at q̇ = 0 exactly, else 0).
TEST(ReversalWeights, PerJointSpeeds) {
  const int n = 4;
  ReversalWeights a(10.0, 1e-3, 2, 0.05, 3.0, n), b(10.0, 1e-3, 2, 1.0, 3.0, n);
  ReversalWeights c(10.0, 1e-3, 2, 1.0, 3.0, n);
  VectorX qd(n), v0 = VectorX::Constant(n, 0.05), zero = VectorX::Zero(n);
  qd << 0.0, 0.02, 0.5, -0.04;
  for (int k = 0; k < 50; ++k) {
    qd *= 0.98;
    a.prepare(qd, 1e-3);
    b.prepare(qd, 1e-3, v0);
    c.prepare(qd, 1e-3, zero);
    ASSERT_TRUE(bitEqual(a.rootWeights(), b.rootWeights())) << k;
    a.commit();
    b.commit();
    c.commit();
  }
  EXPECT_TRUE(bitEqual(a.share(), b.share()));
  EXPECT_EQ(c.share()[0], 1.0);  // at rest throughout
  for (int j = 1; j < n; ++j) EXPECT_EQ(c.share()[j], 0.0) << j;
  // Far beyond v_0 the indicator is exp(−v²) down to its last subnormal, and 0 where exp gives 0.
  ReversalWeights d(10.0, 1e-3, 2, 1.0, 3.0, 3);
  VectorX fast(3);
  fast << std::sqrt(740.0), std::sqrt(745.0), std::sqrt(750.0);
  d.prepare(fast, 1e-3, VectorX::Ones(3));  // the first sample: every stage at its own indicator
  d.commit();
  for (int j = 0; j < 3; ++j) EXPECT_EQ(d.share()[j], std::exp(-fast[j] * fast[j])) << j;
  EXPECT_GT(d.share()[0], 0.0);
  EXPECT_EQ(d.share()[2], 0.0);
  // unit(): every √w_j exactly 1 (a share below 1.1e-16 gives 1 − z = 1 in double), and only then.
  EXPECT_TRUE(d.unit());
  ReversalWeights e(10.0, 1e-3, 2, 0.05, 3.0, 2);
  VectorX far = VectorX::Constant(2, 1.0), near = far;
  near[1] = 0.01;
  e.prepare(far, 1e-3);
  EXPECT_TRUE(e.unit());
  for (int j = 0; j < 2; ++j) EXPECT_EQ(e.rootWeights()[j], 1.0) << j;
  e.prepare(near, 1e-3);
  EXPECT_FALSE(e.unit());
  EXPECT_LT(e.rootWeights()[1], 1.0);
  e.reset();
  EXPECT_TRUE(e.unit());
}

// reversal_weight_speed: auto: the memory's Θ and N are the weighted sums with v_0,j = k σ̂_j, σ̂ from an
// independent QdNoiseEstimator on the same noisy q̇; σ̂ finds the noise, and the weights are not trivial. On
// noise-free data (σ̂ ≈ 0) every row keeps its full weight.
TEST(ReversalWeights, AutoSpeedFollowsTheNoiseEstimate) {
  const Model m = test::smoothPanda();
  const int n = m.dof();
  for (const double sigma : {1e-2, 0.0}) {
    ControllerConfig cfg = weightedConfig(m, ControllerKind::Rclrc);
    cfg.reversal_weight_speed = 0.0;
    cfg.reversal_weight_speed_auto = true;
    cfg.reversal_weight_noise_factor = 2.5;
    AdaptiveController ctrl(m, cfg);
    ASSERT_NE(ctrl.reversalWeights(), nullptr);
    ASSERT_NE(ctrl.qdNoiseEstimator(), nullptr);
    ReversalWeights w(cfg.alpha, cfg.dt, cfg.filter_order, 1.0, cfg.reversal_weight_power, n);
    QdNoiseEstimator est(n, cfg.dt);
    const int N = ctrl.numParameters();
    MatrixX Th = MatrixX::Zero(N, N);
    VectorX Nv = VectorX::Zero(N);
    Replay r(m);
    Command cmd(n);
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0.0, 1.0);
    double smallest_late = 1.0;
    for (int k = 0; k < 3000; ++k) {
      r.at(k);
      VectorX qd = r.qd;
      for (int j = 0; j < n; ++j) qd[j] += sigma * g(rng);
      ASSERT_EQ(ctrl.step(Measurement{r.q, qd}, Reference{r.q_d, r.qd_d, r.qdd_d}, cmd), Status::Ok);
      est.prepare(qd);
      est.commit();
      w.prepare(qd, cfg.dt, cfg.reversal_weight_noise_factor * est.sigma());
      w.commit();
      ASSERT_TRUE(bitEqual(ctrl.reversalWeights()->rootWeights(), w.rootWeights())) << k;
      const VectorX d = w.rootWeights().cwiseAbs2();
      if (k >= 1000) smallest_late = std::min(smallest_late, d.minCoeff());
      const MatrixX& P = ctrl.filteredRegressor();
      Th.noalias() += cfg.dt * P.transpose() * d.asDiagonal() * P;
      Nv.noalias() += cfg.dt * P.transpose() * d.asDiagonal() * ctrl.filteredTorque();
    }
    EXPECT_LE((ctrl.memory().theta() - Th).cwiseAbs().maxCoeff(), 1e-10 * Th.cwiseAbs().maxCoeff()) << sigma;
    EXPECT_LE((ctrl.memory().n() - Nv).cwiseAbs().maxCoeff(), 1e-10 * Nv.cwiseAbs().maxCoeff()) << sigma;
    if (sigma > 0.0) {
      for (int j = 0; j < n; ++j) EXPECT_NEAR(ctrl.qdNoiseEstimator()->sigma()[j], sigma, 0.1 * sigma) << j;
      EXPECT_LT(smallest_late, 0.5);  // rows near a reversal count less than half
    } else {
      EXPECT_LT(ctrl.qdNoiseEstimator()->sigma().maxCoeff(), 1e-5);
      EXPECT_GT(smallest_late, 0.999);  // noise-free: the weights leave the data as it is
    }
  }
}

// learn() feeds the estimator too (replay of a log with reversal_weight_speed: auto), in both modes.
TEST(ReversalWeights, LearnFeedsTheNoiseEstimate) {
  const Model m = test::smoothPanda();
  const int n = m.dof();
  ControllerConfig cfg = weightedConfig(m, ControllerKind::Rclrc);
  cfg.reversal_weight_speed = 0.0;
  cfg.reversal_weight_speed_auto = true;
  AdaptiveController ctrl(m, cfg);
  Replay r(m);
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 3e-3);
  const VectorX tau = VectorX::Zero(n);
  for (int k = 0; k < 4000; ++k) {
    r.at(k);
    VectorX qd = r.qd;
    for (int j = 0; j < n; ++j) qd[j] += g(rng);
    ASSERT_EQ(ctrl.learn(Measurement{r.q, qd}, tau, k < 2000 ? AdaptiveController::LearnMode::FiltersOnly
                                                   : AdaptiveController::LearnMode::Full),
              Status::Ok);
  }
  for (int j = 0; j < n; ++j) EXPECT_NEAR(ctrl.qdNoiseEstimator()->sigma()[j], 3e-3, 3e-4) << j;
}

// The default is auto; 0 turns the weights off, a given speed wins over auto, auto yields to qd_noise.
TEST(ReversalWeights, AutoByDefaultAndConfigErrorsNameTheField) {
  const Model m = test::smoothPanda();
  const int N = computeBaseParameters(m).m + 3 * m.dof();
  const ControllerConfig def = ControllerConfig::paperDefaults(m, N);
  EXPECT_EQ(def.reversal_weight_speed, 0.0);
  EXPECT_TRUE(def.reversal_weight_speed_auto);
  EXPECT_TRUE(def.reversalWeightsAuto());
  ASSERT_NE(AdaptiveController(m, def).reversalWeights(), nullptr);
  EXPECT_NE(AdaptiveController(m, def).qdNoiseEstimator(), nullptr);
  const ControllerConfig off = parseControllerConfig("reversal_weight_speed: 0\n", m, N);
  EXPECT_FALSE(off.reversal_weight_speed_auto);
  EXPECT_FALSE(off.reversalWeightsOn());
  EXPECT_EQ(AdaptiveController(m, off).reversalWeights(), nullptr);
  ControllerConfig slotine = weightedConfig(m, ControllerKind::SlotineLi);  // no memory: nothing to weight
  EXPECT_EQ(AdaptiveController(m, slotine).reversalWeights(), nullptr);
  const ControllerConfig c = parseControllerConfig("reversal_weight_speed: 0.03\nreversal_weight_power: 2\n", m, N);
  EXPECT_EQ(c.reversal_weight_speed, 0.03);
  EXPECT_FALSE(c.reversal_weight_speed_auto);  // a given speed clears auto
  EXPECT_EQ(c.reversal_weight_power, 2.0);
  const AdaptiveController ctrl(m, c);
  ASSERT_NE(ctrl.reversalWeights(), nullptr);
  EXPECT_EQ(ctrl.reversalWeights()->speed(), 0.03);
  EXPECT_EQ(ctrl.reversalWeights()->order(), c.filter_order);
  auto message = [&](const std::string& yaml) { return configError(m, N, yaml); };
  EXPECT_NE(message("reversal_weight_speed: -1\n").find("reversal_weight_speed"), std::string::npos);
  EXPECT_NE(message("reversal_weight_power: 0\n").find("reversal_weight_power"), std::string::npos);
  const std::string both = message("reversal_weight_speed: 0.03\nqd_noise: 0.01\n");
  EXPECT_NE(both.find("qd_noise"), std::string::npos) << both;
  EXPECT_NE(both.find("reversal_weight_speed"), std::string::npos) << both;
  // auto: v_0 = k σ̂
  const ControllerConfig a =
      parseControllerConfig("reversal_weight_speed: auto\nreversal_weight_noise_factor: 2\n", m, N);
  EXPECT_TRUE(a.reversal_weight_speed_auto);
  EXPECT_EQ(a.reversal_weight_speed, 0.0);
  EXPECT_EQ(a.reversal_weight_noise_factor, 2.0);
  EXPECT_EQ(def.reversal_weight_noise_factor, 3.0);
  const ControllerConfig fixed_then_auto =
      parseControllerConfig("reversal_weight_speed: auto\n", m, N, "cfg.yaml", &c);  // over a given speed
  EXPECT_TRUE(fixed_then_auto.reversalWeightsAuto());
  EXPECT_EQ(fixed_then_auto.reversal_weight_speed, 0.0);
  const AdaptiveController ca(m, a);
  EXPECT_NE(ca.reversalWeights(), nullptr);
  EXPECT_NE(ca.qdNoiseEstimator(), nullptr);
  EXPECT_NE(message("reversal_weight_speed: auto\nreversal_weight_noise_factor: 0\n")
                .find("reversal_weight_noise_factor"), std::string::npos);
  EXPECT_NE(message("reversal_weight_speed: fast\n").find("reversal_weight_speed"), std::string::npos);
  // auto beside qd_noise: the weights yield (the compensation assumes unweighted rows)
  const ControllerConfig auto_qd =
      parseControllerConfig("reversal_weight_speed: auto\nqd_noise: 0.01\n", m, N);
  EXPECT_FALSE(auto_qd.reversalWeightsOn());
  EXPECT_EQ(AdaptiveController(m, auto_qd).reversalWeights(), nullptr);
  // a given speed beside auto (set in C++): the given speed acts
  ControllerConfig both_ways = a;
  both_ways.reversal_weight_speed = 0.03;
  EXPECT_NO_THROW(both_ways.validate(m.dof(), N));
  EXPECT_FALSE(both_ways.reversalWeightsAuto());
  const AdaptiveController cb(m, both_ways);
  ASSERT_NE(cb.reversalWeights(), nullptr);
  EXPECT_EQ(cb.reversalWeights()->speed(), 0.03);
}

}  // namespace
// Per-joint row weights (joint_weights). autoJointWeights against the mass matrix built column by column from
// inverse dynamics (M e_j = ID(q, 0, e_j) − ID(q, 0, 0)), not from the CRBA it uses.
TEST(JointWeights, AutoFromTheMassMatrixRows) {
  for (const Model& m : {test::smoothPanda(), loadRobot("ur5e"), loadRobot("iiwa14")}) {
    const int n = m.dof();
    Data data(m);
    const VectorX zero = VectorX::Zero(n);
    const VectorX base = inverseDynamics(m, data, m.home, zero, zero);
    MatrixX M(n, n);
    for (int j = 0; j < n; ++j) M.col(j) = inverseDynamics(m, data, m.home, zero, VectorX::Unit(n, j)) - base;
    const VectorX rows = M.rowwise().norm();
    const VectorX w = autoJointWeights(m);
    ASSERT_EQ(w.size(), n) << m.name;
    for (int j = 0; j < n; ++j) {
      const double expect = std::min(1e6, std::pow(rows.maxCoeff() / rows[j], 2));
      EXPECT_NEAR(w[j], expect, 1e-9 * expect) << m.name << " " << j;
    }
    EXPECT_EQ(w.minCoeff(), 1.0) << m.name;  // the heaviest joint's rows keep their weight
  }
  // A joint whose rows carry (almost) no inertia gets the cap, not an infinite weight.
  Model light = test::smoothPanda();
  light.joints.back().W.setZero();
  const VectorX w = autoJointWeights(light);
  EXPECT_EQ(w[light.dof() - 1], 1e6);
  EXPECT_TRUE(w.allFinite());
}

ControllerConfig jointWeightedConfig(const Model& m, ControllerKind kind, bool reversal) {
  ControllerConfig c = weightedConfig(m, kind);
  if (!reversal) {
    c.reversal_weight_speed = 0.0;
    c.reversal_weight_speed_auto = false;
  }
  c.joint_weights_auto = true;
  return c;
}

// The memory's Θ and N are Σ T Φ_fᵀ D Φ_f and Σ T Φ_fᵀ D τ_f with D = diag(ω) (auto weights), times the
// reversal weights of an independent run when those are on too; and not the unweighted sums.
TEST_P(WeightedKinds, JointWeightsInTheMemory) {
  const Model m = test::smoothPanda();
  const int n = m.dof();
  const VectorX omega = autoJointWeights(m);
  for (const bool reversal : {false, true}) {
    const ControllerConfig cfg = jointWeightedConfig(m, GetParam(), reversal);
    AdaptiveController ctrl(m, cfg);
    ASSERT_EQ(ctrl.reversalWeights() != nullptr, reversal);
    ASSERT_EQ(ctrl.jointRootWeights().size(), n);
    EXPECT_LE((ctrl.jointRootWeights().cwiseAbs2() - omega).cwiseAbs().maxCoeff(), 1e-12 * omega.maxCoeff());
    ReversalWeights w(cfg.alpha, cfg.dt, cfg.filter_order, 0.05, cfg.reversal_weight_power, n);
    const Sums sums = weightedSums(m, cfg, ctrl, [&](const VectorX& qd) {
      w.prepare(qd, cfg.dt);
      w.commit();
      return reversal ? VectorX(w.rootWeights().cwiseAbs2().cwiseProduct(omega)) : omega;
    });
    const MatrixX& Th = sums.theta;
    const MatrixX& ThU = sums.theta_unweighted;
    const VectorX& Nv = sums.n;
    const double scale = Th.cwiseAbs().maxCoeff();
    EXPECT_LE((ctrl.memory().theta() - Th).cwiseAbs().maxCoeff(), 1e-10 * scale) << reversal;
    EXPECT_LE((ctrl.memory().n() - Nv).cwiseAbs().maxCoeff(), 1e-10 * Nv.cwiseAbs().maxCoeff()) << reversal;
    EXPECT_GT((ctrl.memory().theta() - ThU).cwiseAbs().maxCoeff(), 1e-2 * scale) << reversal;
  }
}

TEST_P(WeightedKinds, JointWeightsNoAllocRejectedInputAndReset) {
  const Model m = test::smoothPanda();
  noAllocRejectedInputAndReset(m, jointWeightedConfig(m, GetParam(), true));
}

// Auto by default; `auto`, `none` and given weights from YAML, a given list winning over auto; errors name
// the field; auto yields to qd_noise, and given weights beside it are refused; no memory, nothing to weight.
TEST(JointWeights, ConfigAndPrecedence) {
  const Model m = test::smoothPanda();
  const int n = m.dof(), N = computeBaseParameters(m).m + 3 * n;
  const ControllerConfig def = ControllerConfig::paperDefaults(m, N);
  EXPECT_TRUE(def.jointWeightsAuto());  // the default
  EXPECT_EQ(AdaptiveController(m, def).jointRootWeights().size(), n);
  const ControllerConfig none = parseControllerConfig("joint_weights: none\n", m, N);
  EXPECT_FALSE(none.jointWeightsOn());
  EXPECT_EQ(AdaptiveController(m, none).jointRootWeights().size(), 0);
  const ControllerConfig a = parseControllerConfig("joint_weights: auto\n", m, N, "cfg.yaml", &none);
  EXPECT_TRUE(a.jointWeightsAuto());
  EXPECT_EQ(AdaptiveController(m, a).jointRootWeights().size(), n);
  const ControllerConfig g =
      parseControllerConfig("joint_weights: [1, 2, 3, 4, 5, 6, 7]\n", m, N, "cfg.yaml", &a);
  EXPECT_FALSE(g.joint_weights_auto);  // a given list clears auto
  const AdaptiveController cg(m, g);
  for (int j = 0; j < n; ++j) EXPECT_EQ(cg.jointRootWeights()[j], std::sqrt(j + 1.0)) << j;
  ControllerConfig with_noise = a;
  with_noise.qd_noise = VectorX::Constant(n, 0.01);
  EXPECT_FALSE(with_noise.jointWeightsOn());
  EXPECT_EQ(AdaptiveController(m, with_noise).jointRootWeights().size(), 0);
  ControllerConfig slotine = a;
  slotine.kind = ControllerKind::SlotineLi;
  EXPECT_EQ(AdaptiveController(m, slotine).jointRootWeights().size(), 0);
  for (const std::string bad : {"joint_weights: [1, 2]\n", "joint_weights: [1, 1, 1, 1, 1, 1, 0]\n",
                                "joint_weights: [1, 1, 1, 1, 1, 1, 2e6]\n", "joint_weights: heavy\n",
                                "joint_weights: [1, 1, 1, 1, 1, 1, 1]\nqd_noise: 0.01\n"}) {
    const std::string e = configError(m, N, bad);
    EXPECT_NE(e.find("joint_weights"), std::string::npos) << bad << ": " << e;
  }
}

}  // namespace rclrc
