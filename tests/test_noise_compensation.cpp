// q̇-noise compensation of the excitation matrix (issue #10, remedy 2): the channel gains against their closed
// forms, the compensated Θ's expectation against the noise-free Θ (averaged over seeds), and the controller's
// PD guard.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rclrc/control/controller.hpp"
#include "rclrc/learning/excitation_memory.hpp"
#include "rclrc/learning/filtered_regressor.hpp"
#include "rclrc/learning/noise_compensation.hpp"
#include "alloc_guard.hpp"
#include "test_helpers.hpp"

namespace rclrc {
namespace {

// Exact discrete sums of the first-order AF filter (c1_0 = α_d, c1_i = −α_d g (1−g)^{i−1}): s11 = α_d² 2/(2−g).
TEST(NoiseChannelGains, FirstOrderClosedForm) {
  for (const double alpha : {5.0, 10.0, 40.0}) {
    const double T = 1e-3, g = -std::expm1(-alpha * T), ad = g / T;
    const NoiseChannelGains c = noiseChannelGains(NoiseFilterKind::AccelerationFree, 1, alpha, 0.0, T);
    EXPECT_NEAR(c.s11, ad * ad * 2.0 / (2.0 - g), 1e-12 * c.s11) << alpha;
    EXPECT_LE(c.s12 * c.s12, c.s11 * c.s22 * (1.0 + 1e-12));  // a Gram matrix
  }
}

// For T → 0 the sums become T times the integrals of |H(iω)|² dω/2π of the continuous channels:
// AF L: Φ1 αs/(s+α) (diverges: α² per sample), viscous α/(s+α) → α/2; AF L²: α²s/(s+α)² → α³/4, α²/(s+α)² → α/4;
// DDF L: λ_d s/(s+λ_d) α/(s+α) → λ_d²α²/(2(λ_d+α)), viscous α/2; the torque channel is the viscous one delayed, so
// its cross sum with Φ1 vanishes for L² (an odd integrand) and is −α²T/2·(per sample) for L.
TEST(NoiseChannelGains, ContinuousLimits) {
  const double T = 1e-5;
  const NoiseChannelGains l1 = noiseChannelGains(NoiseFilterKind::AccelerationFree, 1, 5.0, 0.0, T);
  EXPECT_NEAR(l1.s11, 25.0, 0.01 * 25.0);
  EXPECT_NEAR(l1.s22 / T, 2.5, 0.01 * 2.5);
  const NoiseChannelGains l2 = noiseChannelGains(NoiseFilterKind::AccelerationFree, 2, 10.0, 0.0, T);
  EXPECT_NEAR(l2.s11 / T, 250.0, 0.01 * 250.0);
  EXPECT_NEAR(l2.s22 / T, 2.5, 0.01 * 2.5);
  EXPECT_LT(std::abs(l2.cross), 1e-2 * l2.s11);
  const NoiseChannelGains d1 = noiseChannelGains(NoiseFilterKind::Ddf, 1, 5.0, 50.0, T);
  EXPECT_NEAR(d1.s11 / T, 2500.0 * 25.0 / 110.0, 0.01 * 2500.0 * 25.0 / 110.0);
  EXPECT_NEAR(d1.s22 / T, 2.5, 0.01 * 2.5);
  EXPECT_THROW(noiseChannelGains(NoiseFilterKind::AccelerationFree, 3, 5.0, 0.0, T), std::invalid_argument);
  EXPECT_THROW(noiseChannelGains(NoiseFilterKind::Ddf, 1, 5.0, 0.0, T), std::invalid_argument);
}

// Multi-sine joint motion (rad, rad/s); speeds well above the Coulomb smoothing most of the time.
void motion(const Model& model, double t, VectorX& q, VectorX& qd) {
  for (int j = 0; j < model.dof(); ++j) {
    const double w1 = 0.8 + 0.27 * j, w2 = 2.1 + 0.13 * j;
    q[j] = model.home[j] + 0.7 * std::sin(w1 * t + 0.5 * j) + 0.25 * std::cos(w2 * t);
    qd[j] = 0.7 * w1 * std::cos(w1 * t + 0.5 * j) - 0.25 * w2 * std::sin(w2 * t);
  }
}

struct Windows {
  MatrixX raw, compensated;
};
// Θ over a 4 s window after a 1 s warm-up of the filter, from q̇ + ν (ν white, σ on every joint; σ = 0: clean).
Windows thetaOf(const Model& model, const BaseParameters& bp, int order, double alpha, double sigma,
                unsigned seed) {
  const int n = model.dof(), N = bp.m + 3 * n;
  const double T = 1e-3;
  auto filter = [&] {
    std::unique_ptr<FilteredRegressorBase> f =
        std::make_unique<AccelerationFreeFilteredRegressor>(model, bp, alpha, T);
    if (order == 2) f = std::make_unique<SecondOrderFilteredRegressor>(std::move(f), model, bp, alpha, T);
    return f;
  };
  QdNoiseCompensation comp(model, bp, VectorX::Constant(n, sigma),
                           noiseChannelGains(NoiseFilterKind::AccelerationFree, order, alpha, 0.0, T));
  // The same samples through a plain filter and through one with the compensation (its Φ2 mean correction).
  std::unique_ptr<FilteredRegressorBase> f = filter(), fc = filter();
  EXPECT_TRUE(fc->setNoiseCompensation(&comp));
  ExcitationMemory::Options o;
  o.dt = T;
  o.window = 4.0;
  o.check_every = 1000000;  // no selection: the window's sums only
  ExcitationMemory raw(n, N, o), compensated(n, N, o);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  VectorX q(n), qd(n), tau = VectorX::Zero(n);  // Θ does not depend on τ
  for (int k = 0; k < 5000; ++k) {
    motion(model, k * T, q, qd);
    if (sigma > 0.0)
      for (int j = 0; j < n; ++j) qd[j] += sigma * noise(rng);
    f->update(q, qd, tau);
    fc->update(q, qd, tau);  // evaluates comp for this sample
    if (k < 1000) continue;
    raw.push(f->phiF(), f->tauF(), false);
    compensated.push(fc->phiF(), fc->tauF(), false, &comp.lastRows());
  }
  return {raw.theta(), compensated.theta()};
}

// E[Θ_compensated] = Θ_clean on the compensated channels (link and viscous columns), averaged over seeds; the
// uncompensated mean is biased by ~Σ T B. The remainder is what the compensation neglects (Φ2's noise, the
// Coulomb columns) and the seeds' spread.
void checkUnbiased(int order, double alpha, double sigma, int seeds, double max_ratio) {
  Model model = test::randomChain(3, 11);
  model.friction.smoothing = VectorX::Constant(3, 0.2);
  model.finalize();
  const BaseParameters bp = computeBaseParameters(model);
  const int k = bp.m + model.dof();  // link and viscous columns
  const MatrixX clean = thetaOf(model, bp, order, alpha, 0.0, 1).raw.topLeftCorner(k, k);
  MatrixX mean_raw = MatrixX::Zero(k, k), mean_comp = MatrixX::Zero(k, k);
  for (int s = 0; s < seeds; ++s) {
    const Windows w = thetaOf(model, bp, order, alpha, sigma, 100 + s);
    mean_raw += w.raw.topLeftCorner(k, k) / seeds;
    mean_comp += w.compensated.topLeftCorner(k, k) / seeds;
  }
  const double bias_raw = (mean_raw - clean).norm(), bias_comp = (mean_comp - clean).norm();
  EXPECT_GT(bias_raw, 1e-3 * clean.norm()) << "the noise must bias Θ measurably for the test to mean anything";
  EXPECT_LT(bias_comp, max_ratio * bias_raw) << "order " << order << ": raw bias " << bias_raw
                                             << ", compensated " << bias_comp << ", |Θ| " << clean.norm();
  std::printf("order %d alpha %g sigma %g: |Θ| %.4g, bias raw %.4g, compensated %.4g (%d seeds)\n", order, alpha,
              sigma, clean.norm(), bias_raw, bias_comp, seeds);
}

TEST(QdNoiseCompensation, CompensatedThetaIsUnbiasedFirstOrder) { checkUnbiased(1, 5.0, 0.05, 40, 0.1); }
TEST(QdNoiseCompensation, CompensatedThetaIsUnbiasedSecondOrder) { checkUnbiased(2, 10.0, 0.3, 40, 0.2); }

// The per-push rows average to the full bias: over n consecutive pushes at one q, Σ ZᵀZ = n B(q) /n · n.
TEST(QdNoiseCompensation, RoundRobinRowsSumToTheBias) {
  Model model = test::randomChain(4, 5);
  model.finalize();
  const BaseParameters bp = computeBaseParameters(model);
  const int n = model.dof();
  VectorX sigma(n);
  sigma << 0.01, 0.02, 0.0, 0.005;
  QdNoiseCompensation comp(model, bp, sigma, noiseChannelGains(NoiseFilterKind::AccelerationFree, 2, 10.0, 0.0, 1e-3));
  std::mt19937 rng(3);
  const VectorX q = test::randomVector(n, rng, 1.5);
  MatrixX sum = MatrixX::Zero(bp.m + 3 * n, bp.m + 3 * n);
  for (int k = 0; k < n; ++k) sum += comp.rows(q, 7 * n + k).transpose() * comp.rows(q, 7 * n + k);
  const MatrixX B = comp.bias(q);
  EXPECT_LT((sum / n - B).norm(), 1e-12 * B.norm());
  // B is σ²-weighted: joint 2 (σ = 0) contributes nothing, so B's viscous entry of joint 2 is zero.
  EXPECT_EQ(B(bp.m + 2, bp.m + 2), 0.0);
  EXPECT_GT(B(bp.m + 1, bp.m + 1), 0.0);
  EXPECT_THROW(QdNoiseCompensation(model, bp, VectorX::Constant(n - 1, 0.01), comp.gains()), std::invalid_argument);
}

// The PD guard: with the compensation on and σ configured far above the noise (here: none), Θ_k is indefinite;
// before the first selection the law uses no window data (the Slotine–Li step), and every Θ_e selected is
// positive definite. The step stays Ok and the estimate finite.
TEST(QdNoiseCompensation, PdGuardBeforeTheFirstSelection) {
  Model m = Model::panda();
  m.friction.smoothing = VectorX::Constant(m.dof(), 0.01);
  m.finalize();
  const int N = computeBaseParameters(m).m + 3 * m.dof();
  ControllerConfig c = ControllerConfig::paperDefaults(m, N);
  c.tau_d = 2.0;
  ControllerConfig plain = c;
  plain.kind = ControllerKind::SlotineLi;
  c.qd_noise = VectorX::Constant(m.dof(), 5.0);  // wildly overestimated: B swamps Φ_fᵀΦ_f
  AdaptiveController guarded(m, c), slotine(m, plain);
  ASSERT_NE(guarded.noiseCompensation(), nullptr);
  EXPECT_EQ(slotine.noiseCompensation(), nullptr);
  const int n = m.dof();
  VectorX q(n), qd(n), qdd(n), q_d(n), qd_d(n);
  Command cmd(n), cmd2(n);
  bool same = true;
  for (int k = 0; k < 3000; ++k) {
    const double t = 1e-3 * k;
    for (int j = 0; j < n; ++j) {
      q_d[j] = m.home[j] + 0.5 * std::sin((0.9 + 0.3 * j) * t);
      qd_d[j] = 0.5 * (0.9 + 0.3 * j) * std::cos((0.9 + 0.3 * j) * t);
      qdd[j] = -0.5 * (0.9 + 0.3 * j) * (0.9 + 0.3 * j) * std::sin((0.9 + 0.3 * j) * t);
      q[j] = q_d[j] - 0.01 * std::sin(1.3 * t + j);
      qd[j] = qd_d[j] - 0.013 * std::cos(1.3 * t + j);
    }
    ASSERT_EQ(guarded.step(Measurement{q, qd}, Reference{q_d, qd_d, qdd}, cmd), Status::Ok) << k;
    ASSERT_EQ(slotine.step(Measurement{q, qd}, Reference{q_d, qd_d, qdd}, cmd2), Status::Ok) << k;
    if (!guarded.memory().excited()) same = same && guarded.estimate() == slotine.estimate();
  }
  EXPECT_TRUE(same) << "before the first selection the guarded law is the Slotine–Li step";
  EXPECT_TRUE(guarded.estimate().allFinite());
  // Θ_k is indefinite here (the compensation exceeds the data), so nothing can have been selected...
  const Eigen::SelfAdjointEigenSolver<MatrixX> eig(guarded.memory().theta());
  EXPECT_LT(eig.eigenvalues()[0], 0.0);
  EXPECT_EQ(guarded.memory().selectionVersion(), 0);
  // ...while a correctly configured compensation (no noise: σ = 0 entries are off) selects as usual.
  ControllerConfig off = c;
  off.qd_noise.setZero();
  EXPECT_EQ(AdaptiveController(m, off).noiseCompensation(), nullptr);
}

}  // namespace
}  // namespace rclrc

namespace rclrc {
namespace {
// The compensated step keeps the real-time contract: no allocation, before and after the first selection, for
// rclrc (the filter evaluates the compensation) and clrc (the controller does).
TEST(QdNoiseCompensation, NoAllocationInTheStep) {
  Model m = Model::panda();
  m.friction.smoothing = VectorX::Constant(m.dof(), 0.01);
  m.finalize();
  const int n = m.dof(), N = computeBaseParameters(m).m + 3 * n;
  for (const ControllerKind kind : {ControllerKind::Rclrc, ControllerKind::Clrc}) {
    ControllerConfig c = ControllerConfig::paperDefaults(m, N, kind);
    c.tau_d = 2.0;
    c.qd_noise = VectorX::Constant(n, 1e-5);  // small: this short, weakly exciting motion must still select
    AdaptiveController ctrl(m, c);
    VectorX q(n), qd(n), qdd(n), q_d(n), qd_d(n);
    Command cmd(n);
    auto at = [&](int k) {
      const double t = 1e-3 * k;
      for (int j = 0; j < n; ++j) {
        const double w = 0.9 + 0.3 * j;
        q_d[j] = m.home[j] + 0.5 * std::sin(w * t);
        qd_d[j] = 0.5 * w * std::cos(w * t);
        qdd[j] = -0.5 * w * w * std::sin(w * t);
        q[j] = q_d[j] - 0.01 * std::sin(1.3 * t + j);
        qd[j] = qd_d[j] - 0.013 * std::cos(1.3 * t + j);
      }
    };
    at(0);
    ASSERT_EQ(ctrl.step(Measurement{q, qd}, Reference{q_d, qd_d, qdd}, cmd), Status::Ok);  // sizes the buffers
    bool ok = true;
    long allocations = 0;
    {
      test::AllocGuard guard;
      for (int k = 1; k < 4000; ++k) {
        at(k);
        ok = ok && ctrl.step(Measurement{q, qd}, Reference{q_d, qd_d, qdd}, cmd) == Status::Ok;
      }
      allocations = guard.count();
    }
    EXPECT_TRUE(ok);
    EXPECT_EQ(allocations, 0) << toString(kind);
    EXPECT_GT(ctrl.memory().selectionVersion(), 0) << toString(kind);
  }
}

TEST(QdNoiseCompensation, ConfigErrorsNameTheField) {
  const Model m = Model::panda();
  const int N = computeBaseParameters(m).m + 3 * m.dof();
  auto message = [&](const std::string& yaml) {
    try {
      parseControllerConfig(yaml, m, N, "c.yaml").validate(m.dof(), N);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("qd_noise: -0.01").find("qd_noise[0]"), std::string::npos);
  EXPECT_NE(message("qd_noise: [0.01, 0.01]").find("qd_noise"), std::string::npos);
  EXPECT_NE(message("qd_noise: 1e9").find("qd_noise[0]"), std::string::npos);
  EXPECT_EQ(message("qd_noise: [0.01, 0.01, 0.01, 0.01, 0.005, 0.005, 0]"), "no error");
}
}  // namespace
}  // namespace rclrc
