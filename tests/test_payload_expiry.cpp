// Expiry of the stored data (docs/payload.md): the paper's rule keeps stale Θ_e after a parameter jump, the
// aged score and the restart test replace it and move the fixed point Θ_e⁻¹N_e to the new parameters; the
// test stays quiet on noise-floor data; config fields; no allocation on the new paths (memory and
// controller).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "alloc_guard.hpp"
#include "rclrc/control/config.hpp"
#include "rclrc/control/controller.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/learning/excitation_memory.hpp"
#include "rclrc/model/loaders.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/simulation/study.hpp"

using namespace rclrc;
using Opt = ExcitationMemory::Options;

namespace {

constexpr int kRows = 3, kParams = 6;

/// dt = 10 ms, τ_d = 2 s in blocks of 10 (K = 20, 200 pushes), a check every push, unspread.
Opt smallOptions() {
  Opt o;
  o.dt = 0.01;
  o.window = 2.0;
  o.block_steps = 10;
  o.check_every = 1;
  o.max_iterations = 200;
  return o;
}

VectorX W1() {
  VectorX w(kParams);
  w << 1.0, -2.0, 0.5, 3.0, -1.5, 0.8;
  return w;
}
VectorX W2() {  // a "payload": two entries change by 10-20 %
  VectorX w = W1();
  w[1] *= 1.2;
  w[3] *= 1.1;
  return w;
}

/// Synthetic Φ_f (entries uniform in ±amplitude, columns spread over a decade) and τ_f = Φ_f W + noise.
struct Source {
  std::mt19937 rng{7};
  std::uniform_real_distribution<double> u{-1.0, 1.0};
  std::normal_distribution<double> g{0.0, 1.0};
  MatrixX Phi = MatrixX(kRows, kParams);
  VectorX tau = VectorX(kRows);
  void next(const VectorX& W, double amplitude, double noise = 0.0) {
    for (int j = 0; j < kParams; ++j)
      for (int i = 0; i < kRows; ++i) Phi(i, j) = amplitude * u(rng) * std::pow(10.0, -j / 5.0);
    tau.noalias() = Phi * W;
    for (int i = 0; i < kRows; ++i) tau[i] += noise * g(rng);
  }
};

/// Phase 1: W1 at amplitude 1 for 1000 pushes; phase 2: W2 at amplitude 0.7 (its windows have about half
/// the λ_min of phase 1's, so the paper's argmax never replaces the phase-1 Θ_e) for `after` pushes.
void runJump(ExcitationMemory& mem, int after = 2000) {
  Source src;
  for (int k = 0; k < 1000; ++k) src.next(W1(), 1.0), mem.push(src.Phi, src.tau);
  for (int k = 0; k < after; ++k) src.next(W2(), 0.7), mem.push(src.Phi, src.tau);
}

/// Options with the restart test at θ = 1e-3.
Opt restartOptions() {
  Opt o = smallOptions();
  o.expiry.restart_threshold = 1e-3;
  return o;
}

/// Phase 1 alone: W1 at amplitude 1 for 1000 pushes.
void phaseOne(ExcitationMemory& mem, Source& src) {
  for (int k = 0; k < 1000; ++k) src.next(W1(), 1.0), mem.push(src.Phi, src.tau);
}

double relErr(const VectorX& a, const VectorX& b) {
  return (a - b).norm() / b.norm();
}

VectorX fixedPoint(const ExcitationMemory& mem) {
  VectorX w(mem.params());
  mem.leastSquaresEstimate(w);
  return w;
}

}  // namespace

TEST(PayloadExpiry, PaperRuleKeepsStaleThetaE) {
  ExcitationMemory mem(kRows, kParams, smallOptions());
  runJump(mem);
  const std::int64_t v = mem.selectionVersion();
  ASSERT_GT(v, 0);
  // Every phase-2 window is less excited than the stored one: Θ_e is phase 1's, its fit is W1, forever.
  EXPECT_LT(relErr(fixedPoint(mem), W1()), 1e-9);
  EXPECT_GT(relErr(fixedPoint(mem), W2()), 1e-2);
  runJump(mem, 0);  // more of the same
  EXPECT_EQ(mem.restarts(), 0);
}

TEST(PayloadExpiry, RestartTestReplacesStaleData) {
  Opt o = smallOptions();
  o.expiry.restart_threshold = 1e-3;
  ExcitationMemory mem(kRows, kParams, o);
  runJump(mem);
  EXPECT_GE(mem.restarts(), 1);
  EXPECT_LE(mem.restarts(), 2);
  EXPECT_GT(mem.maxResidualStatistic(), o.expiry.restart_threshold);
  // After the restart the argmax ran on phase-2 data only: the fixed point is the new parameter vector.
  EXPECT_LT(relErr(fixedPoint(mem), W2()), 1e-9);
  // And the stored fit the test uses is that of the current Θ_e.
  EXPECT_EQ(mem.fitVersion(), mem.selectionVersion());
  EXPECT_LT(relErr(mem.storedFit(), W2()), 1e-9);
}

TEST(PayloadExpiry, RestartFiresOnlyAfterTheJump) {
  ExcitationMemory mem(kRows, kParams, restartOptions());
  Source src;
  phaseOne(mem, src);
  EXPECT_EQ(mem.restarts(), 0);
  int fired_at = -1;
  for (int k = 0; k < 1000 && fired_at < 0; ++k) {
    src.next(W2(), 0.7);
    mem.push(src.Phi, src.tau);
    if (mem.restarts() > 0) fired_at = k;
  }
  // A 10-20 % change is seen within a few blocks of the jump (the window holds 200 pushes), and the window
  // is then empty: the new data start from nothing.
  ASSERT_GE(fired_at, 0);
  EXPECT_LT(fired_at, 60);
  EXPECT_EQ(mem.windowSteps(), 0);
  EXPECT_DOUBLE_EQ(mem.bar(), 0.0);
}

// A window with almost none of the stored data's content (rows weighted near 0, as the reversal weights do
// in a hold) does not fire the test, even with data that disagree with the stored fit; new data still do.
TEST(PayloadExpiry, RestartTestSkipsAnEmptiedWindow) {
  ExcitationMemory mem(kRows, kParams, restartOptions());
  Source src;
  phaseOne(mem, src);
  ASSERT_EQ(mem.restarts(), 0);
  const VectorX tiny = VectorX::Constant(kRows, 1e-9);  // √w: w = 1e-18, the window's trace ~1e-18 of Θ_e's
  for (int k = 0; k < 600; ++k) {
    src.next(W2(), 1.0);
    src.tau += VectorX::Constant(kRows, 0.3);  // and inconsistent with any parameters
    mem.push(src.Phi, src.tau, true, nullptr, &tiny);
  }
  EXPECT_EQ(mem.restarts(), 0);
  EXPECT_LT(mem.theta().trace(), ExcitationMemory::kMinWindowShare * mem.thetaE().trace());
  for (int k = 0; k < 1000 && mem.restarts() == 0; ++k) src.next(W2(), 0.7), mem.push(src.Phi, src.tau);
  EXPECT_GE(mem.restarts(), 1);
  // The same pushes at full weight do fire: what the test skips is the window's emptiness, not the data.
  ExcitationMemory full(kRows, kParams, restartOptions());
  Source s2;
  phaseOne(full, s2);
  for (int k = 0; k < 600 && full.restarts() == 0; ++k) {
    s2.next(W2(), 1.0);
    s2.tau += VectorX::Constant(kRows, 0.3);
    full.push(s2.Phi, s2.tau);
  }
  EXPECT_GE(full.restarts(), 1);
}

TEST(PayloadExpiry, AgedScoreDecaysExponentially) {
  Opt o = smallOptions();
  o.expiry.rate = 0.5;  // 1/s
  ExcitationMemory mem(kRows, kParams, o);
  Source src;
  int k = 0;
  bool selected = false;
  // Fill until a selection: the score then ages from σ_e at the selecting push (unspread: the same push).
  for (; k < 1000; ++k) {
    src.next(W1(), 1.0);
    selected = mem.push(src.Phi, src.tau);
    if (selected && k > 300) break;
  }
  ASSERT_TRUE(selected);
  const double sigma = mem.sigmaE();
  EXPECT_DOUBLE_EQ(mem.bar(), sigma);
  for (int m = 1; m <= 150; ++m) {
    src.next(W1(), 1.0);
    mem.push(src.Phi, src.tau, /*accept=*/false);  // no selection: only the age grows
    if (m % 50 == 0) {
      EXPECT_NEAR(mem.bar(), sigma * std::exp(-0.5 * 0.01 * m), 1e-14 * sigma) << m;
    }
  }
  EXPECT_DOUBLE_EQ(mem.sigmaE(), sigma);  // σ_e itself is λ_min(Θ_e): it does not age
}

TEST(PayloadExpiry, AgingAloneLetsNewerWindowsWin) {
  Opt o = smallOptions();
  o.expiry.rate = 1.0;  // the stored score halves in 0.7 s; phase-2 windows have ~half the λ_min
  ExcitationMemory mem(kRows, kParams, o);
  runJump(mem);
  EXPECT_EQ(mem.restarts(), 0);
  EXPECT_LT(relErr(fixedPoint(mem), W2()), 1e-9);
}

TEST(PayloadExpiry, RestartTestQuietOnNoiseFloor) {
  // One parameter vector and noise on τ_f (1e-3 of its size): the statistic stays near its floor, well under
  // the threshold that catches the jump above, over 25 windows.
  Opt o = smallOptions();
  o.expiry.restart_threshold = 1e-3;
  ExcitationMemory mem(kRows, kParams, o);
  Source src;
  for (int k = 0; k < 5000; ++k)
    src.next(W1(), 1.0 + 0.3 * std::sin(0.01 * k), 2e-3), mem.push(src.Phi, src.tau);
  EXPECT_EQ(mem.restarts(), 0);
  EXPECT_GT(mem.maxResidualStatistic(), 0.0);  // the test ran
  EXPECT_LT(mem.maxResidualStatistic(), 0.3 * o.expiry.restart_threshold);
}

TEST(PayloadExpiry, OffIsThePaperRuleBitForBit) {
  // expiry {0, 0} must not change a single bit of the selection or of Θ_e, N_e.
  Opt a = smallOptions(), b = smallOptions();
  b.stages = a.stages = 3;
  b.iterations_per_push = a.iterations_per_push = 2;
  ExcitationMemory ma(kRows, kParams, a), mb(kRows, kParams, b);
  Source sa, sb;
  for (int k = 0; k < 3000; ++k) {
    sa.next(k < 1000 ? W1() : W2(), k < 1000 ? 1.0 : 0.7);
    sb.next(k < 1000 ? W1() : W2(), k < 1000 ? 1.0 : 0.7);
    mb.setExpiry({0.0, 0.0});
    ASSERT_EQ(ma.push(sa.Phi, sa.tau), mb.push(sb.Phi, sb.tau)) << k;
  }
  EXPECT_EQ(ma.selectionVersion(), mb.selectionVersion());
  EXPECT_EQ((ma.thetaE() - mb.thetaE()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((ma.nE() - mb.nE()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(ma.sigmaE(), mb.sigmaE());
}

// The filtered samples of the first moments after a change mix the old and the new plant (the filter's
// memory): here a ramp from W1 to W2 over 100 pushes, at a larger amplitude than what follows, so that
// windows holding ramp samples win the argmax. The test fires inside the ramp; without a settling time the new
// window's selections hold ramp samples and their fit misses W2 (until a second restart clears them); with
// Expiry::settle past the ramp's end every selection after the one restart fits W2 to rounding, and the
// window stays empty while it settles.
TEST(PayloadExpiry, RestartSettleKeepsTheTransientOut) {
  for (const double settle : {0.0, 1.5}) {
    Opt o = smallOptions();
    o.expiry.restart_threshold = 1e-3;
    o.expiry.settle = settle;
    ExcitationMemory mem(kRows, kParams, o);
    Source src;
    for (int k = 0; k < 1000; ++k) src.next(W1(), 1.0), mem.push(src.Phi, src.tau);
    ASSERT_EQ(mem.restarts(), 0);
    int fired_at = -1;
    bool empty_while_settling = true;
    double worst_fit = 0.0;  // over the selections after the first restart
    std::int64_t version = mem.selectionVersion();
    for (int k = 0; k < 2000; ++k) {
      const double r = std::max(0.0, 1.0 - k / 100.0);  // the old plant's share in the filtered sample
      src.next(W2() + r * (W1() - W2()), k < 100 ? 1.0 : 0.7);
      mem.push(src.Phi, src.tau);
      if (fired_at < 0 && mem.restarts() > 0) {
        fired_at = k;
        EXPECT_EQ(mem.settlingPushes(), std::llround(settle / o.dt));
      }
      if (mem.settlingPushes() > 0) empty_while_settling = empty_while_settling && mem.windowSteps() == 0;
      if (fired_at >= 0 && mem.selectionVersion() != version)
        worst_fit = std::max(worst_fit, relErr(fixedPoint(mem), W2()));
      version = mem.selectionVersion();
    }
    ASSERT_GE(fired_at, 0) << settle;
    EXPECT_LT(fired_at, 50) << settle;  // inside the ramp
    EXPECT_TRUE(empty_while_settling);
    EXPECT_EQ(mem.settlingPushes(), 0);
    if (settle > 0.0) {
      EXPECT_EQ(mem.restarts(), 1);
      EXPECT_LT(worst_fit, 1e-9);
    } else {
      EXPECT_GT(worst_fit, 1e-3);
    }
    EXPECT_LT(relErr(fixedPoint(mem), W2()), 1e-9) << settle;  // in the end both fit the new data
  }
}

TEST(PayloadExpiry, BadOptionsRejectedByName) {
  auto rejected = [](Opt o, const std::string& field) {
    try {
      ExcitationMemory m(kRows, kParams, o);
      FAIL() << field << ": no throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  Opt o = smallOptions();
  o.expiry.rate = -1.0;
  rejected(o, "expiry.rate");
  o = smallOptions();
  o.expiry.restart_threshold = NAN;
  rejected(o, "expiry.restart_threshold");
  o = smallOptions();
  o.expiry.settle = -1.0;
  rejected(o, "expiry.settle");
}

TEST(PayloadExpiry, NoAllocOnExpiryPaths) {
  // Spread checks, aging, the staged fit of W_e, the test and a restart, all inside the guard.
  Opt o = smallOptions();
  o.stages = 3;
  o.iterations_per_push = 2;
  o.expiry = {0.05, 1e-3};
  ExcitationMemory mem(kRows, kParams, o);
  Source src;
  const VectorX w1 = W1(), w2 = W2();  // sized before the guard
  for (int k = 0; k < 500; ++k) src.next(w1, 1.0), mem.push(src.Phi, src.tau);
  long allocations = 0;
  {
    test::AllocGuard guard;
    for (int k = 0; k < 500; ++k) src.next(w1, 1.0), mem.push(src.Phi, src.tau);
    for (int k = 0; k < 2000; ++k) src.next(w2, 0.7), mem.push(src.Phi, src.tau);
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GE(mem.restarts(), 1);
  EXPECT_GT(mem.selectionVersion(), 1);
}

// --- the controller path -------------------------------------------------------------------------------

namespace {

/// Exciting joint motion and the plant's exact inverse-dynamics torque: an open-loop log for learn().
struct Motion {
  explicit Motion(const Model& m) : model(m), data(m), q(m.dof()), qd(m.dof()), qdd(m.dof()) {}
  void at(int k, double dt) {
    const double t = k * dt;
    for (int j = 0; j < model.dof(); ++j) {
      const double w = 0.7 + 0.23 * j;
      q[j] = model.home[j] + 0.4 * std::sin(w * t + j) + 0.2 * std::sin(2.1 * w * t);
      qd[j] = 0.4 * w * std::cos(w * t + j) + 0.42 * w * std::cos(2.1 * w * t);
      qdd[j] = -0.4 * w * w * std::sin(w * t + j) - 0.882 * w * w * std::sin(2.1 * w * t);
    }
  }
  const Model& model;
  Data data;
  VectorX q, qd, qdd;
};

}  // namespace

TEST(PayloadExpiry, ControllerRestartsAfterPayloadWithoutAllocation) {
  Model before = Model::panda();
  before.friction.smoothing.setConstant(0.01);
  const Model after = withPayload(before, 1.5, Vec3(0.0, 0.0, 0.1));
  const int N = computeBaseParameters(before).m + 3 * before.dof();
  ControllerConfig c = ControllerConfig::paperDefaults(before, N);
  c.tau_d = 2.0;
  c.restart_threshold = 1e-3;
  c.expiry_rate = 0.01;
  // θ = 1e-3 is calibrated on unweighted rows: δ's normalization by tr(Θ_k) is not invariant under per-joint
  // weights, which on this short motion keep δ below θ (the study's payload run fires with them: README).
  c.joint_weights_auto = false;
  AdaptiveController ctrl(before, c);
  Motion mo(before);
  int k = 0;
  auto feed = [&](const Model& plant, int steps) {
    bool ok = true;
    for (int s = 0; s < steps; ++s, ++k) {
      mo.at(k, c.dt);
      const VectorX& tau = inverseDynamics(plant, mo.data, mo.q, mo.qd, mo.qdd);
      ok = ok && ctrl.learn({mo.q, mo.qd}, tau) == Status::Ok;
    }
    return ok;
  };
  ASSERT_TRUE(feed(before, 6000));  // the window fills and the test arms (2 s after the last selection)
  EXPECT_EQ(ctrl.memory().options().expiry.restart_threshold, 1e-3);  // the config reached the memory
  EXPECT_EQ(ctrl.memory().restarts(), 0);
  Data d(after);
  Motion mo_after(after);
  long allocations = 0;
  bool ok = true;
  {
    test::AllocGuard guard;
    for (int s = 0; s < 4000; ++s, ++k) {
      mo_after.at(k, c.dt);
      const VectorX& tau = inverseDynamics(after, mo_after.data, mo_after.q, mo_after.qd, mo_after.qdd);
      ok = ok && ctrl.learn({mo_after.q, mo_after.qd}, tau) == Status::Ok;
    }
    allocations = guard.count();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
  EXPECT_GE(ctrl.memory().restarts(), 1);
  EXPECT_TRUE(ctrl.estimate().allFinite());
}

TEST(PayloadExpiry, ConfigFieldsParsedAndValidated) {
  const Model m = Model::panda();
  const int N = computeBaseParameters(m).m + 3 * m.dof();
  const ControllerConfig c =
      parseControllerConfig("expiry_rate: 0.02\nrestart_threshold: 1e-3\nrestart_settle: 0.5\n", m, N);
  EXPECT_EQ(c.expiry_rate, 0.02);
  EXPECT_EQ(c.restart_threshold, 1e-3);
  EXPECT_EQ(c.restart_settle, 0.5);
  EXPECT_EQ(AdaptiveController(m, c).memory().options().expiry.settle, 0.5);  // it reaches the memory
  const ControllerConfig d = parseControllerConfig("", m, N);
  EXPECT_EQ(d.expiry_rate, 0.0);  // off by default: the paper's rule
  EXPECT_EQ(d.restart_threshold, 0.0);
  EXPECT_EQ(d.restart_settle, 2.0);
  for (const auto& [yaml, field] : {std::pair<std::string, std::string>{"expiry_rate: -0.1", "expiry_rate"},
                                    {"restart_threshold: -1", "restart_threshold"},
                                    {"restart_threshold: .nan", "restart_threshold"},
                                    {"expiry_rate: fast", "expiry_rate"},
                                    {"restart_threshold: [1, 2]", "restart_threshold"},
                                    {"restart_settle: -1", "restart_settle"}}) {
    try {
      parseControllerConfig(yaml, m, N, "cfg.yaml");
      ADD_FAILURE() << yaml << ": no error";
    } catch (const LoadError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("cfg.yaml: " + field), std::string::npos) << yaml << " -> " << what;
    }
  }
}

TEST(PayloadExpiry, WithPayloadAddsAPointMassToTheLastLink) {
  const Model m = Model::panda();
  const Model p = withPayload(m, 1.5, Vec3(0.0, 0.0, 0.1));
  const int n = m.dof();
  for (int i = 0; i < n - 1; ++i) EXPECT_EQ((p.joints[i].W - m.joints[i].W).norm(), 0.0);
  Vec10 dW = p.joints[n - 1].W - m.joints[n - 1].W;
  Vec10 expect;  // m, m c, J_o = m (cᵀc I − c cᵀ) of a point mass at (0, 0, 0.1)
  expect << 1.5, 0, 0, 0.15, 0.015, 0.015, 0, 0, 0, 0;
  EXPECT_LT((dW - expect).norm(), 1e-15);
  EXPECT_THROW(withPayload(m, -1.0, Vec3::Zero()), std::invalid_argument);
}
