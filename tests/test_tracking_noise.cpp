// The q̇-noise mean of the law's tracking term (tracking_qd_noise, addTrackingNoiseMean; docs/robustness.md,
// "The law's bias"): Y and e_s share the measured q̇, so Yᵀe_s has a noise mean. Checked by Monte Carlo against
// the noise-free Yᵀe_s, through the controller's own step, for no allocation, and for the config's errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rclrc/control/controller.hpp"
#include "rclrc/learning/noise_compensation.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "alloc_guard.hpp"
#include "test_helpers.hpp"

namespace rclrc {
namespace {

using test::smoothPanda;

// The correction removes the correlation of Y's noise with e_s's: E[Y(q̇° + ν)ᵀ e_s(ν) + correction(q̇° + ν)] =
// E[Y(q̇° + ν)]ᵀ e_s° in the friction entries (viscous: v°, Coulomb: E[s(v° + ν)], the column's own mean, which
// the correction does not touch), with speeds near the Coulomb smoothing (where s' is large) and σ = ε; without
// it the viscous and Coulomb entries are off by many standard errors (so the check can fail).
// e_s = (q̇_d − q̇) + Λ(q_d − q), as in the control law.
TEST(TrackingNoise, CorrectedTermHasNoNoiseCorrelation) {
  const Model model = smoothPanda();
  const BaseParameters bp = computeBaseParameters(model);
  const int n = model.dof(), m = bp.m, N = m + 3 * n;
  RegressorData rd(model);
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double sigma = 0.01, Lambda = 10.0;
  VectorX q(n), qd0(n), q_d(n), qd_d(n), qdd_d(n);
  for (int j = 0; j < n; ++j) {
    q[j] = model.home[j] + 0.3 * gauss(rng);
    qd0[j] = 0.01 * (j - 3);  // −0.03 … 0.03 rad/s: around the reversal, ±3 ε
    q_d[j] = q[j] + 0.002 * gauss(rng);
    qd_d[j] = qd0[j] + 0.005 * gauss(rng);
    qdd_d[j] = 0.5 * gauss(rng);
  }
  const VectorX sig = VectorX::Constant(n, sigma);
  auto tracking = [&](const VectorX& qd, VectorX& out) {
    const VectorX qr_d = qd_d + Lambda * (q_d - q);
    const VectorX qr_dd = qdd_d + Lambda * (qd_d - qd);
    const VectorX es = (qd_d - qd) + Lambda * (q_d - q);
    MatrixX Y(n, N);
    controlRegressor(model, rd, bp, q, qd, qr_d, qr_dd, Y);
    out = Y.transpose() * es;
  };
  VectorX clean(N);
  tracking(qd0, clean);
  const VectorX es0 = (qd_d - qd0) + Lambda * (q_d - q);
  const int K = 200000;
  VectorX sum_raw = VectorX::Zero(N), sum_cor = VectorX::Zero(N), sq_cor = VectorX::Zero(N), t(N), qd(n);
  VectorX sum_s = VectorX::Zero(n);
  for (int k = 0; k < K; ++k) {
    for (int j = 0; j < n; ++j) qd[j] = qd0[j] + sigma * gauss(rng);
    for (int j = 0; j < n; ++j) sum_s[j] += model.coulombShape(j, qd[j]);
    tracking(qd, t);
    sum_raw += t;
    addTrackingNoiseMean(model, sig, m, qd, t);
    sum_cor += t;
    sq_cor += (t - clean).cwiseAbs2();
  }
  VectorX expect = clean;  // E[Y]ᵀ e_s°: the Coulomb entries with the column's mean
  for (int j = 0; j < n; ++j) expect[m + n + j] = sum_s[j] / K * es0[j];
  EXPECT_LT((expect.segment(m, n) - qd0.cwiseProduct(es0)).cwiseAbs().maxCoeff(), 1e-12);
  int biased_raw = 0;
  for (int i = m; i < m + 2 * n; ++i) {  // f_v and f_c entries (f_o's column has no q̇)
    const double se = std::sqrt(sq_cor[i] / K / K);
    EXPECT_LT(std::abs(sum_cor[i] / K - expect[i]), 4.5 * se) << "entry " << i << " (m = " << m << ")";
    if (std::abs(sum_raw[i] / K - expect[i]) > 10.0 * se) ++biased_raw;
  }
  EXPECT_GE(biased_raw, 2 * n - 2) << "without the correction the friction entries are biased";
}

// The step adds T Γ times the correction to Ŵ before the first selection (A = Γ⁻¹ there): two controllers that
// differ only in tracking_qd_noise, one step, for every adaptive controller. Link entries are untouched.
TEST(TrackingNoise, OneStepMovesTheEstimateByTGammaTimesTheCorrection) {
  const Model model = smoothPanda();
  const BaseParameters bp = computeBaseParameters(model);
  const int n = model.dof(), m = bp.m, N = m + 3 * n;
  VectorX q = model.home, qd(n), q_d = model.home, qd_d(n), qdd(n);
  for (int j = 0; j < n; ++j) qd[j] = 0.004 * (j - 3), qd_d[j] = 0.02, qdd[j] = 0.1;
  const VectorX sigma = VectorX::LinSpaced(n, 0.001, 0.007);
  for (const ControllerKind kind : {ControllerKind::Rclrc, ControllerKind::Clrc, ControllerKind::SlotineLi,
                                    ControllerKind::Carc}) {
    ControllerConfig c = ControllerConfig::paperDefaults(model, N, kind);
    ControllerConfig cn = c;
    cn.tracking_qd_noise = sigma;
    AdaptiveController a(model, c), b(model, cn);
    Command ca(n), cb(n);
    ASSERT_EQ(a.step(Measurement{q, qd}, Reference{q_d, qd_d, qdd}, ca), Status::Ok);
    ASSERT_EQ(b.step(Measurement{q, qd}, Reference{q_d, qd_d, qdd}, cb), Status::Ok);
    EXPECT_EQ(ca.tau, cb.tau) << "the torque does not change";
    VectorX corr = VectorX::Zero(N);
    addTrackingNoiseMean(model, sigma, m, qd, corr);
    const VectorX expect = c.dt * (c.Gamma * corr);
    const VectorX got = b.estimate() - a.estimate();
    EXPECT_LT((got - expect).cwiseAbs().maxCoeff(), 1e-15 + 1e-12 * expect.cwiseAbs().maxCoeff())
        << toString(kind);
    EXPECT_EQ(got.head(m).cwiseAbs().maxCoeff(), 0.0) << toString(kind);
    EXPECT_GT(got.segment(m + n, n).minCoeff(), 0.0) << toString(kind);  // Coulomb entries: s' > 0
  }
}

TEST(TrackingNoise, NoAllocationAndRejectedInputChangesNothing) {
  const Model model = smoothPanda();
  const int n = model.dof(), N = computeBaseParameters(model).m + 3 * n;
  ControllerConfig c = ControllerConfig::paperDefaults(model, N);
  c.tau_d = 2.0;
  c.tracking_qd_noise = VectorX::Constant(n, 0.003);
  AdaptiveController ctrl(model, c);
  test::Replay in(model);
  Command cmd(n);
  auto step = [&] { return ctrl.step(Measurement{in.q, in.qd}, Reference{in.q_d, in.qd_d, in.qdd_d}, cmd); };
  in.at(0);
  ASSERT_EQ(step(), Status::Ok);
  bool ok = true;
  long allocations = 0;
  {
    test::AllocGuard guard;
    for (int k = 1; k < 3000; ++k) {
      in.at(k);
      ok = ok && step() == Status::Ok;
    }
    allocations = guard.count();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(ctrl.memory().selectionVersion(), 0);
  const VectorX W = ctrl.estimate();
  in.at(3000);
  in.qd[2] = std::nan("");
  EXPECT_EQ(step(), Status::NonFinite);
  EXPECT_EQ(ctrl.estimate(), W);
}

TEST(TrackingNoise, ConfigErrorsNameTheField) {
  const Model sign = Model::panda();  // exact-sign Coulomb term
  const Model smooth = smoothPanda();
  const int N = computeBaseParameters(sign).m + 3 * sign.dof();
  auto message = [&](const std::string& yaml, const Model& m) {
    try {
      const ControllerConfig c = parseControllerConfig(yaml, m, N, "c.yaml");
      c.validate(m.dof(), N);
      AdaptiveController ctrl(m, c);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("tracking_qd_noise: -0.01", smooth).find("tracking_qd_noise[0]"), std::string::npos);
  EXPECT_NE(message("tracking_qd_noise: [0.01, 0.01]", smooth).find("tracking_qd_noise"), std::string::npos);
  EXPECT_NE(message("tracking_qd_noise: .nan", smooth).find("tracking_qd_noise"), std::string::npos);
  EXPECT_NE(message("tracking_qd_noise: 0.003", sign).find("exact-sign"), std::string::npos);
  EXPECT_EQ(message("tracking_qd_noise: 0", sign), "no error");  // off: nothing to correct
  EXPECT_EQ(message("tracking_qd_noise: [0.003, 0.003, 0.003, 0.003, 0.002, 0.002, 0]", smooth), "no error");
  EXPECT_EQ(message("tracking_qd_noise: 0.003\nreversal_weight_speed: 0.03\nqd_noise: 0", smooth), "no error");
  ControllerConfig c = parseControllerConfig("tracking_qd_noise: 0.003", smooth, N, "c.yaml");
  ASSERT_EQ(c.tracking_qd_noise.size(), smooth.dof());
  EXPECT_EQ(c.tracking_qd_noise.minCoeff(), 0.003);
}

// White noise of a different σ per joint on a smooth multi-sine q̇ at 1 kHz: σ̂ within 3 % after 60 s, and the
// smooth q̇ alone gives σ̂ below 1e-5 (its second difference is T² q⃛).
TEST(QdNoiseEstimator, RecoversWhiteNoiseAndIgnoresASmoothSignal) {
  const Model model = smoothPanda();
  const int n = model.dof();
  const VectorX sigma = VectorX::LinSpaced(n, 0.001, 0.02);
  QdNoiseEstimator noisy(n, 1e-3), clean(n, 1e-3);
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  VectorX q(n), qd(n), qdd(n), qdm(n);
  EXPECT_EQ(noisy.sigma().cwiseAbs().maxCoeff(), 0.0);
  for (int k = 0; k < 60000; ++k) {
    test::reference(model, 1e-3 * k, q, qd, qdd);
    for (int j = 0; j < n; ++j) qdm[j] = qd[j] + sigma[j] * gauss(rng);
    noisy.prepare(qdm);
    noisy.commit();
    clean.prepare(qd);
    clean.commit();
    if (k < 2) {
      EXPECT_EQ(noisy.sigma().cwiseAbs().maxCoeff(), 0.0) << "no second difference yet";
    }
  }
  for (int j = 0; j < n; ++j) EXPECT_NEAR(noisy.sigma()[j], sigma[j], 0.03 * sigma[j]) << j;
  EXPECT_LT(clean.sigma().maxCoeff(), 1e-5);
  EXPECT_GT(clean.sigma().minCoeff(), 0.0);
  // prepare alone changes nothing; reset forgets.
  const VectorX before = noisy.sigma();
  qdm.setConstant(100.0);
  noisy.prepare(qdm);
  EXPECT_EQ(noisy.sigma(), before);
  EXPECT_GT(noisy.candidateSigma().maxCoeff(), before.maxCoeff());
  noisy.reset();
  EXPECT_EQ(noisy.sigma().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(QdNoiseEstimator(0, 1e-3), std::invalid_argument);
  EXPECT_THROW(QdNoiseEstimator(n, 0.0), std::invalid_argument);
  EXPECT_THROW(QdNoiseEstimator(n, 1e-3, 1e-4), std::invalid_argument);
}

// `tracking_qd_noise: auto` in the controller: its σ̂ follows the measured noise, the step stays allocation-free,
// and a rejected input leaves σ̂ (and the estimate) unchanged; the config's rules.
TEST(QdNoiseEstimator, AutoInTheController) {
  const Model model = smoothPanda();
  const int n = model.dof(), N = computeBaseParameters(model).m + 3 * n;
  ControllerConfig c = parseControllerConfig("tracking_qd_noise: auto\ntau_d: 2", model, N, "c.yaml");
  EXPECT_TRUE(c.tracking_qd_noise_auto);
  EXPECT_EQ(c.tracking_qd_noise.size(), 0);
  AdaptiveController ctrl(model, c);
  ASSERT_NE(ctrl.qdNoiseEstimator(), nullptr);
  EXPECT_TRUE(ControllerConfig::paperDefaults(model, N).trackingNoiseAuto());  // the default
  const ControllerConfig off =
      parseControllerConfig("tracking_qd_noise: 0\nreversal_weight_speed: 0", model, N, "c.yaml");
  EXPECT_FALSE(off.trackingNoiseAuto());
  EXPECT_EQ(AdaptiveController(model, off).qdNoiseEstimator(), nullptr);
  test::Replay in(model);
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.004);
  Command cmd(n);
  auto step = [&](int k) {
    in.at(k);
    for (int j = 0; j < n; ++j) in.qd[j] += gauss(rng);
    return ctrl.step(Measurement{in.q, in.qd}, Reference{in.q_d, in.qd_d, in.qdd_d}, cmd);
  };
  ASSERT_EQ(step(0), Status::Ok);
  bool ok = true;
  long allocations = 0;
  {
    test::AllocGuard guard;
    for (int k = 1; k < 20000; ++k) ok = ok && step(k) == Status::Ok;
    allocations = guard.count();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
  for (int j = 0; j < n; ++j) EXPECT_NEAR(ctrl.qdNoiseEstimator()->sigma()[j], 0.004, 0.1 * 0.004) << j;
  const VectorX s = ctrl.qdNoiseEstimator()->sigma(), W = ctrl.estimate();
  in.at(20000);
  in.qd[1] = std::nan("");
  EXPECT_EQ(ctrl.step(Measurement{in.q, in.qd}, Reference{in.q_d, in.qd_d, in.qdd_d}, cmd), Status::NonFinite);
  EXPECT_EQ(ctrl.qdNoiseEstimator()->sigma(), s);
  EXPECT_EQ(ctrl.estimate(), W);
  ctrl.reset();
  EXPECT_EQ(ctrl.qdNoiseEstimator()->sigma().cwiseAbs().maxCoeff(), 0.0);
  // A given σ wins over auto; on an exact-sign Coulomb term auto corrects the viscous entry only.
  const Model sign = Model::panda();
  AdaptiveController on_sign(sign,
                             parseControllerConfig("tracking_qd_noise: auto\ntau_d: 2", sign, N, "c.yaml"));
  const ControllerConfig plain_cfg =
      parseControllerConfig("tau_d: 2\ntracking_qd_noise: 0", sign, N, "c.yaml");
  AdaptiveController plain(sign, plain_cfg);
  VectorX added = VectorX::Zero(N);
  const VectorX sig = VectorX::Constant(n, 0.004);
  addTrackingNoiseMean(sign, sig, N - 3 * n, in.qd, added);
  for (int j = 0; j < n; ++j) {
    EXPECT_EQ(added[N - 3 * n + j], 0.004 * 0.004) << j;  // viscous
    EXPECT_EQ(added[N - 2 * n + j], 0.0) << j;            // exact-sign Coulomb: left alone
  }
  Command c_sign(n), c_plain(n);
  bool sign_ok = true;
  for (int k = 0; k < 3000; ++k) {
    in.at(k);
    for (int j = 0; j < n; ++j) in.qd[j] += gauss(rng);
    const Reference ref{in.q_d, in.qd_d, in.qdd_d};
    sign_ok = sign_ok && on_sign.step(Measurement{in.q, in.qd}, ref, c_sign) == Status::Ok;
    plain.step(Measurement{in.q, in.qd}, ref, c_plain);
  }
  EXPECT_TRUE(sign_ok);
  EXPECT_TRUE(on_sign.estimate().allFinite());
  for (int j = 0; j < n; ++j) EXPECT_NEAR(on_sign.qdNoiseEstimator()->sigma()[j], 0.004, 0.1 * 0.004) << j;
  EXPECT_NE(on_sign.estimate(), plain.estimate());  // the viscous correction acts
  ControllerConfig both = c, given = c;  // auto and a given σ set in C++: the given σ acts
  both.tracking_qd_noise = given.tracking_qd_noise = VectorX::Constant(n, 0.001);
  given.tracking_qd_noise_auto = false;
  EXPECT_NO_THROW(both.validate(n, N));
  EXPECT_FALSE(both.trackingNoiseAuto());
  AdaptiveController c_both(model, both), c_given(model, given);
  Command cb(n), cg(n);
  for (int k = 0; k < 500; ++k) {
    in.at(k);
    for (int j = 0; j < n; ++j) in.qd[j] += gauss(rng);
    const Reference ref{in.q_d, in.qd_d, in.qdd_d};
    ASSERT_EQ(c_both.step(Measurement{in.q, in.qd}, ref, cb), Status::Ok);
    ASSERT_EQ(c_given.step(Measurement{in.q, in.qd}, ref, cg), Status::Ok);
  }
  EXPECT_EQ(c_both.estimate(), c_given.estimate());
  EXPECT_EQ(parseControllerConfig("tracking_qd_noise: 0.001", model, N, "c.yaml", &c).tracking_qd_noise_auto,
            false);  // a given σ clears auto
}

}  // namespace
}  // namespace rclrc
