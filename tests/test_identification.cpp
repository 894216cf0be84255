// Logs, exact-Δt filtering, zero-phase smoothing, batch identification and the online replay
// (identification/*.hpp) on simulated data whose true parameters are known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "rclrc/control/controller.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/identification/identify.hpp"
#include "rclrc/identification/replay.hpp"
#include "rclrc/identification/smoothing.hpp"
#include "rclrc/learning/filtered_regressor.hpp"
#include "rclrc/simulation/simulator.hpp"
#include "rclrc/trajectories/fourier.hpp"
#include "test_helpers.hpp"

namespace rclrc {
namespace {

using test::relErr;
using test::smoothPanda;

std::string header(int n) {
  std::string h = "t";
  for (const char* p : {"q", "qd", "tau"})
    for (int j = 1; j <= n; ++j) {  // appended piece by piece: GCC 12 warns (-Wrestrict) on "," + string
      h += ',';
      h += p;
      h += std::to_string(j);
    }
  return h + "\n";
}

std::string row(double t, int n, double v = 0.5) {
  std::ostringstream s;
  s << t;
  for (int c = 0; c < 3 * n; ++c) s << "," << v;
  return s.str() + "\n";
}

// The message of the LoadError thrown by parsing `text` ("" if none).
std::string loadError(const std::string& text, int dof = -1) {
  try {
    parseJointLog(text, "bad.csv", dof);
  } catch (const LoadError& e) {
    return e.what();
  }
  return "";
}

TEST(JointLog, ParsesTheFormatAndIgnoresOtherColumns) {
  const std::string text = "t,q1,q2,qd1,qd2,tau1,tau2,sigma_e\r\n0,1,2,3,4,5,6,9\r\n0.001,1.5,2,3,4,5,6e-1,9\n";
  const JointLog log = parseJointLog(text, "ok.csv", 2);
  ASSERT_EQ(log.samples(), 2);
  EXPECT_EQ(log.dof(), 2);
  EXPECT_DOUBLE_EQ(log.t[1], 0.001);
  EXPECT_DOUBLE_EQ(log.q(1, 0), 1.5);
  EXPECT_DOUBLE_EQ(log.qd(0, 1), 4.0);
  EXPECT_DOUBLE_EQ(log.tau(1, 1), 0.6);
  // Column order is free: the header names them.
  const JointLog l2 = parseJointLog("tau1,qd1,q1,t\n1,2,3,0\n4,5,6,1\n", "perm.csv");
  EXPECT_DOUBLE_EQ(l2.q(1, 0), 6.0);
  EXPECT_DOUBLE_EQ(l2.tau(0, 0), 1.0);
}

TEST(JointLog, EveryBadLogIsRejectedWithLineColumnAndReason) {
  const std::string h = header(2);
  struct Case {
    std::string text, expect;
    int dof;
  };
  const std::vector<Case> cases = {
      {"", "empty log", -1},
      {"q1,qd1,tau1\n0,0,0\n", "line 1: missing column t", -1},
      {"t,q1,q2,qd1,tau1,tau2\n", "missing column qd2", -1},
      {"t,q1,qd1,tau1,tau2\n", "joint count differs", -1},
      {"t,q1,q1,qd1,tau1\n", "duplicate column name", -1},
      {h + row(0, 2) + "0.001,1,1,1,1,1\n", "line 3: missing cells: expected 7 columns, got 6", -1},
      {h + row(0, 2) + "0.001,1,1,1,1,1,1,1\n", "line 3: extra cells: expected 7 columns, got 8", -1},
      {h + row(0, 2) + "0.001,1,abc,1,1,1,1\n", "line 3: column 3 (q2): not a number 'abc'", -1},
      {h + row(0, 2) + "0.001,1,1,nan,1,1,1\n", "line 3: column 4 (qd1): not finite 'nan'", -1},
      {h + row(0, 2) + "0.001,1,1,1,1,1e999,1\n", "column 6 (tau1): value out of range", -1},
      {h + row(0, 2) + "0.001,1,1,1,1,1,\n", "column 7 (tau2): not a number ''", -1},
      {h + row(0.002, 2) + row(0.001, 2), "line 3: column 1 (t): time does not increase", -1},
      {h + row(0.002, 2) + row(0.002, 2), "time does not increase", -1},
      {h + row(0, 2) + "\n" + row(0.001, 2), "line 3: blank line inside the data", -1},
      {h + row(0, 2), "at least 2 samples", -1},
      {h + row(0, 2) + row(0.001, 2), "the log has 2 joints, the robot 7", 7},
  };
  for (const Case& c : cases) {
    const std::string msg = loadError(c.text, c.dof);
    EXPECT_NE(msg.find("bad.csv: "), std::string::npos) << c.text;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "got: " << msg << "\nfor:\n" << c.text;
  }
  // A blank line at the end is fine.
  EXPECT_EQ(loadError(h + row(0, 2) + row(0.001, 2) + "\n\n"), "");
  EXPECT_THROW(loadJointLog("/nonexistent/log.csv"), LoadError);
  EXPECT_THROW(loadJointLog("/tmp"), LoadError);
}

TEST(JointLog, GapsAndMedianStep) {
  std::string text = header(1);
  for (double t : {0.0, 0.001, 0.002, 0.0109, 0.0119}) text += row(t, 1);
  const JointLog log = parseJointLog(text);
  EXPECT_NEAR(log.medianStep(), 0.001, 1e-12);
  const auto gaps = log.gaps(0.005);
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].index, 3);
  EXPECT_NEAR(gaps[0].step, 0.0089, 1e-12);
}

// The q̇ noise estimate (second difference, MAD): white noise of known σ per joint on a smooth motion, at an
// irregular ~1 kHz with a gap, is recovered to a few percent; the noise-free motion gives ~1e-6 (its Δt²q⃛).
TEST(Smoothing, QdNoiseEstimateRecoversWhiteNoise) {
  const int K = 20000, n = 3;
  JointLog log;
  log.t.resize(K);
  log.q = log.qd = log.tau = MatrixX::Zero(K, n);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> jitter(0.9e-3, 1.1e-3);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double sigma[n] = {3e-3, 1e-2, 0.0};
  double t = 0.0;
  JointLog clean;
  for (int k = 0; k < K; ++k) {
    log.t[k] = t;
    for (int j = 0; j < n; ++j) log.qd(k, j) = 0.8 * std::cos((1.1 + 0.4 * j) * t);
    t += k == 5000 ? 8.5e-3 : jitter(rng);
  }
  clean = log;
  for (int k = 0; k < K; ++k)
    for (int j = 0; j < n; ++j) log.qd(k, j) += sigma[j] * noise(rng);
  const VectorX est = estimateQdNoise(log), est_clean = estimateQdNoise(clean);
  EXPECT_NEAR(est[0], 3e-3, 0.03 * 3e-3);
  EXPECT_NEAR(est[1], 1e-2, 0.03 * 1e-2);
  EXPECT_LT(est[2], 1e-5);
  EXPECT_LT(est_clean.maxCoeff(), 1e-5);
  JointLog tiny = log;
  tiny.t.conservativeResize(2);
  tiny.qd.conservativeResize(2, n);
  EXPECT_THROW(estimateQdNoise(tiny), std::invalid_argument);
}

TEST(Smoothing, SavitzkyGolayIsExactOnCubicsAndTheirSlopes) {
  const SavitzkyGolay sg(21, 3);
  const int K = 100;
  const double h = 1e-3;
  MatrixX x(K, 2), v, d;
  for (int i = 0; i < K; ++i) {
    const double t = i * h;
    x(i, 0) = 1.0 - 2.0 * t + 30.0 * t * t - 400.0 * t * t * t;
    x(i, 1) = std::sin(0.0 * t) + 3.0;
  }
  sg.apply(x, 0, h, v);
  sg.apply(x, 1, h, d);
  for (int i = 0; i < K; ++i) {  // also at the ends, where the first/last window's fit is evaluated
    const double t = i * h;
    EXPECT_NEAR(v(i, 0), x(i, 0), 1e-11);
    EXPECT_NEAR(d(i, 0), -2.0 + 60.0 * t - 1200.0 * t * t, 1e-8);
    EXPECT_NEAR(d(i, 1), 0.0, 1e-9);
  }
  EXPECT_THROW(SavitzkyGolay(20, 3), std::invalid_argument);
  EXPECT_THROW(SavitzkyGolay(3, 3), std::invalid_argument);
}

// A smooth joint trajectory (rad, rad/s, rad/s²).
void smoothState(const Model& model, double t, VectorX& q, VectorX& qd, VectorX& qdd) {
  for (int j = 0; j < model.dof(); ++j) {
    const double w1 = 0.7 + 0.23 * j, w2 = 1.9 + 0.11 * j;
    q[j] = model.home[j] + 0.6 * std::sin(w1 * t + 0.3 * j) + 0.2 * std::cos(w2 * t);
    qd[j] = 0.6 * w1 * std::cos(w1 * t + 0.3 * j) - 0.2 * w2 * std::sin(w2 * t);
    qdd[j] = -0.6 * w1 * w1 * std::sin(w1 * t + 0.3 * j) - 0.2 * w2 * w2 * std::cos(w2 * t);
  }
}

// A log of the model's own inverse dynamics (a continuous torque) sampled at the given times.
JointLog sampledLog(const Model& model, const std::vector<double>& times) {
  const int n = model.dof(), K = static_cast<int>(times.size());
  Data data(model);
  JointLog log;
  log.source = "sampled";
  log.t.resize(K);
  log.q.resize(K, n);
  log.qd.resize(K, n);
  log.tau.resize(K, n);
  VectorX q(n), qd(n), qdd(n);
  for (int k = 0; k < K; ++k) {
    smoothState(model, times[static_cast<std::size_t>(k)], q, qd, qdd);
    log.t[k] = times[static_cast<std::size_t>(k)];
    log.q.row(k) = q.transpose();
    log.qd.row(k) = qd.transpose();
    log.tau.row(k) = inverseDynamics(model, data, q, qd, qdd).transpose();
  }
  return log;
}

VectorX trueW(const Model& m, const BaseParameters& bp) {
  VectorX W(bp.m + 3 * m.dof());
  W << bp.P_p * m.linkParameters(), m.frictionParameters();
  return W;
}

// Max over samples 1.. of ‖Φ_f W − τ_f‖∞ for a filtered regressor fed with the log, each update over step(k).
template <class Filter, class StepFn>
double identityResidual(Filter& f, const JointLog& log, const VectorX& W, StepFn step) {
  double worst = 0.0;
  VectorX tau(log.dof());
  for (int k = 0; k < log.samples(); ++k) {
    tau = k ? VectorX(0.5 * (log.tau.row(k - 1) + log.tau.row(k)).transpose()) : VectorX(log.tau.row(0).transpose());
    f.update(log.q.row(k).transpose(), log.qd.row(k).transpose(), tau, step(k));
    if (k > 200) worst = std::max(worst, (f.phiF() * W - f.tauF()).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(ExactStepFiltering, VariableStepUpdateEqualsTheUniformFilterOnAUniformLog) {
  const Model model = smoothPanda();
  const BaseParameters bp = computeBaseParameters(model);
  const double T = 1e-3;
  std::vector<double> times;
  for (int k = 0; k < 3000; ++k) times.push_back(k * T);
  const JointLog log = sampledLog(model, times);
  for (int kind = 0; kind < 2; ++kind) {
    std::unique_ptr<FilteredRegressorBase> a, b;
    if (kind == 0) {
      a = std::make_unique<AccelerationFreeFilteredRegressor>(model, bp, 5.0, T);
      b = std::make_unique<AccelerationFreeFilteredRegressor>(model, bp, 5.0, T);
    } else {
      a = std::make_unique<DdfFilteredRegressor>(model, bp, 5.0, 50.0, T);
      b = std::make_unique<DdfFilteredRegressor>(model, bp, 5.0, 50.0, T);
    }
    double worst = 0.0;
    for (int k = 0; k < log.samples(); ++k) {
      const VectorX q = log.q.row(k).transpose(), qd = log.qd.row(k).transpose();
      const VectorX tau = log.tau.row(k > 0 ? k - 1 : 0).transpose();
      a->update(q, qd, tau);  // the controllers' fixed-period path
      // Steps from the time stamps differ from T by rounding, which takes the general path (gainFor, α_d
      // re-expression) on most samples.
      b->update(q, qd, tau, k > 0 ? log.t[k] - log.t[k - 1] : T);
      worst = std::max(worst, relErr(b->phiF(), a->phiF()));
      worst = std::max(worst, relErr(b->tauF(), a->tauF()));
    }
    EXPECT_LT(worst, 1e-10) << (kind ? "ddf" : "af");
    // The same step exactly takes the same arithmetic: bit for bit.
    auto c = std::make_unique<AccelerationFreeFilteredRegressor>(model, bp, 5.0, T);
    auto d = std::make_unique<AccelerationFreeFilteredRegressor>(model, bp, 5.0, T);
    for (int k = 0; k < 50; ++k) {
      const VectorX q = log.q.row(k).transpose(), qd = log.qd.row(k).transpose(), tau = log.tau.row(k).transpose();
      c->update(q, qd, tau);
      d->update(q, qd, tau, T);
    }
    EXPECT_EQ(c->phiF(), d->phiF());
  }
}

TEST(ExactStepFiltering, IrregularStepsKeepTheAccelerationFreeIdentity) {
  const Model model = smoothPanda();
  const BaseParameters bp = computeBaseParameters(model);
  const VectorX W = trueW(model, bp);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.7e-3, 2.5e-3);  // like the real Panda log's spread
  std::vector<double> uniform, irregular;
  for (int k = 0; k < 4000; ++k) uniform.push_back(k * 1e-3);
  for (double t = 0; t < 4.0; t += u(rng)) irregular.push_back(t);
  const JointLog lu = sampledLog(model, uniform), li = sampledLog(model, irregular);
  auto steps = [](const JointLog& l) { return [&l](int k) { return k ? l.t[k] - l.t[k - 1] : 1e-3; }; };
  AccelerationFreeFilteredRegressor fu(model, bp, 5.0, 1e-3), fi(model, bp, 5.0, 1e-3), fnaive(model, bp, 5.0, 1e-3);
  const double ru = identityResidual(fu, lu, W, steps(lu));
  const double ri = identityResidual(fi, li, W, steps(li));
  const double rn = identityResidual(fnaive, li, W, [](int) { return 1e-3; });  // ignores the real steps
  // O(Δt²): the irregular log (mean step 1.6 ms, up to 2.5 ms) stays within a few times the uniform 1 ms one.
  EXPECT_LT(ru, 2e-4);
  EXPECT_LT(ri, 8.0 * ru);
  EXPECT_GT(rn, 100.0 * ri) << "a fixed-step filter on irregular samples breaks the identity";
}

// A closed-loop simulated log: computed torque along an exciting Fourier trajectory on the RK4 plant, the
// applied torque held over each period (so TorqueHold::Previous is exact), then a hold at the end posture.
JointLog simulatedLog(const Model& plant, double move_s, double hold_s) {
  ExcitationOptions eo;
  eo.candidates = 10;
  eo.duration = move_s;
  const FourierTrajectory traj = designExcitingTrajectory(plant, eo).trajectory;
  const int n = plant.dof();
  SimulatorOptions so;
  so.substeps = 10;
  Simulator sim(plant, so);
  VectorX q(n), qd(n), qdd(n);
  traj.evaluate(0.0, q, qd, qdd);
  sim.reset(q, VectorX::Zero(n));
  Data data(plant);
  const int K = static_cast<int>(std::lround((move_s + hold_s) / 1e-3));
  JointLog log;
  log.source = "simulated";
  log.t.resize(K);
  log.q.resize(K, n);
  log.qd.resize(K, n);
  log.tau.resize(K, n);
  const VectorX L = VectorX::Constant(n, 10.0);
  for (int k = 0; k < K; ++k) {
    const double t = k * 1e-3;
    traj.evaluate(std::min(t, move_s), q, qd, qdd);
    if (t > move_s) qd.setZero(), qdd.setZero();
    const VectorX e = q - sim.q(), ed = qd - sim.qd();
    const VectorX a = qdd + 2.0 * L.cwiseProduct(ed) + L.cwiseProduct(L).cwiseProduct(e);
    const VectorX tau = inverseDynamics(plant, data, sim.q(), sim.qd(), a);
    log.t[k] = t;
    log.q.row(k) = sim.q().transpose();
    log.qd.row(k) = sim.qd().transpose();
    log.tau.row(k) = tau.transpose();
    sim.step(tau);
  }
  return log;
}

// The log with white noise of deviation sigma on every measured q̇ (seeded).
JointLog withQdNoise(const JointLog& clean, double sigma, unsigned seed) {
  JointLog noisy = clean;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int k = 0; k < noisy.samples(); ++k)
    for (int j = 0; j < noisy.qd.cols(); ++j) noisy.qd(k, j) += noise(rng);
  return noisy;
}

TEST(Identification, AfRecoversThePlantFromANoiseFreeSimulatedLog) {
  const Model plant = smoothPanda();
  const BaseParameters bp = computeBaseParameters(plant);
  const VectorX W = trueW(plant, bp);
  const int m = bp.m, n = plant.dof();
  const JointLog log = simulatedLog(plant, 20.0, 0.0);
  IdentificationOptions o;
  o.tau_hold = TorqueHold::Previous;
  const IdentificationResult r = identify(plant, bp, log, IdentificationMethod::Af, o);
  const double el = relErr(r.W.head(m), W.head(m)), ef = relErr(r.W.tail(3 * n), W.tail(3 * n));
  std::printf("af on the simulated log: link %.3g, friction %.3g (lambda_min %.3g, cond %.3g)\n", el, ef,
              r.lambda_min, r.condition);
  EXPECT_LT(el, 1e-4);
  EXPECT_LT(ef, 1e-4);
  // The scorer sees the same: near-zero validation error for the truth, and for the estimate.
  const UniformLog u = smoothJointLog(log, o.grid_dt, o.smooth_window, o.smooth_order);
  const TorqueScorer scorer(plant, bp, u, splitLog(log, o).validate);
  EXPECT_LT(scorer.score(W).rel_rms, 1e-3);
  EXPECT_LT(scorer.score(r.W).rel_rms, 1e-3);
  EXPECT_GT(scorer.score(0.9 * W).rel_rms, 1e-2);
  // idim on the same log: close, limited by the smoothing's q̈.
  const IdentificationResult ri = identify(plant, bp, log, IdentificationMethod::Idim, o);
  EXPECT_LT(relErr(ri.W.head(m), W.head(m)), 1e-2);
  // A prior with ridge pulls toward it; ridge 0 ignores it.
  IdentificationOptions o2 = o;
  o2.ridge = 1e3;
  const IdentificationResult rr = identify(plant, bp, log, IdentificationMethod::Af, o2, VectorX::Zero(W.size()));
  EXPECT_LT(rr.W.norm(), 0.5 * W.norm());
}

TEST(SecondOrderFilter, KeepsTheIdentityAndRemovesMostOfTheNoiseBias) {
  const Model plant = smoothPanda();
  const BaseParameters bp = computeBaseParameters(plant);
  const VectorX W = trueW(plant, bp);
  const int m = bp.m, n = plant.dof();
  const JointLog clean = simulatedLog(plant, 20.0, 0.0);
  // L² = L applied to the first stage's outputs: its residual is a running convex combination of the first
  // stage's, so it can only be smaller.
  AccelerationFreeFilteredRegressor f1(plant, bp, 5.0, 1e-3);
  SecondOrderFilteredRegressor f2(std::make_unique<AccelerationFreeFilteredRegressor>(plant, bp, 5.0, 1e-3), plant,
                                  bp, 5.0, 1e-3);
  double r1 = 0, r2 = 0;
  for (int k = 0; k < clean.samples(); ++k) {
    const VectorX q = clean.q.row(k).transpose(), qd = clean.qd.row(k).transpose();
    const VectorX tau = clean.tau.row(k > 0 ? k - 1 : 0).transpose();
    f1.update(q, qd, tau);
    f2.update(q, qd, tau);
    EXPECT_EQ(f2.firstStage().phiF(), f1.phiF());
    r1 = std::max(r1, (f1.phiF() * W - f1.tauF()).cwiseAbs().maxCoeff());
    r2 = std::max(r2, (f2.phiF() * W - f2.tauF()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(r1, 2e-3);
  EXPECT_LE(r2, r1 + 1e-12);
  // White q̇ noise (σ = 1e-2 rad/s) biases the batch estimate through α_d Φ1(q, q̇ + noise) (errors in
  // variables); L² cuts it (issue #10's prototype: 2.4e-2 -> 1.6e-3 link). Averaged over three seeds.
  IdentificationOptions o;
  o.alpha = 5.0;
  o.tau_hold = TorqueHold::Previous;
  double e1 = 0, e2 = 0, ec = 0, f1e = 0, f2e = 0, fce = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const JointLog noisy = withQdNoise(clean, 1e-2, seed);
    o.filter_order = 1;
    const VectorX w1 = identify(plant, bp, noisy, IdentificationMethod::Af, o).W;
    o.filter_order = 2;
    const VectorX w2 = identify(plant, bp, noisy, IdentificationMethod::Af, o).W;
    // Remedy 2: L with the bias compensation at the noise's σ as estimated from the log (estimateQdNoise).
    o.filter_order = 1;
    o.qd_noise = estimateQdNoise(noisy);
    EXPECT_NEAR(o.qd_noise.mean(), 1e-2, 5e-4);
    const VectorX wc = identify(plant, bp, noisy, IdentificationMethod::Af, o).W;
    o.qd_noise.resize(0);
    e1 += relErr(w1.head(m), W.head(m)) / 3, e2 += relErr(w2.head(m), W.head(m)) / 3;
    ec += relErr(wc.head(m), W.head(m)) / 3;
    f1e += relErr(w1.tail(3 * n), W.tail(3 * n)) / 3, f2e += relErr(w2.tail(3 * n), W.tail(3 * n)) / 3;
    fce += relErr(wc.tail(3 * n), W.tail(3 * n)) / 3;
  }
  std::printf("q̇ noise 1e-2, batch af at alpha 5: L link %.3g friction %.3g; L^2 link %.3g friction %.3g; "
              "L + compensation link %.3g friction %.3g\n", e1, f1e, e2, f2e, ec, fce);
  EXPECT_LT(e2, e1 / 3.0);
  EXPECT_LT(f2e, f1e);
  EXPECT_LT(ec, e1 / 3.0);
  EXPECT_LT(fce, f1e);
}

// Row weights near reversals (ReversalWeights, docs/robustness.md) on the data they are for: the window's
// least-squares fit Θ⁻¹N from the controller's own learning pass (learn(), open loop: the noise is in the
// measured q̇ only), with and without the weights, σ = 1e-2 rad/s, three seeds; and noise-free, where the
// weighted fit must still recover the plant (the identity holds row by row).
TEST(ReversalWeights, WeightedWindowFitsANoisyLogBetter) {
  const Model plant = smoothPanda();
  const BaseParameters bp = computeBaseParameters(plant);
  const VectorX W = trueW(plant, bp);
  const int m = bp.m, n = plant.dof();
  const JointLog clean = simulatedLog(plant, 20.0, 0.0);
  ControllerConfig cfg = ControllerConfig::paperDefaults(plant, bp.m + 3 * n);
  cfg.tau_d = 25.0;  // the whole log in the window
  cfg.reversal_weight_speed_auto = false;  // v0 = 0: unweighted
  auto fit = [&](const JointLog& log, double v0) {
    ControllerConfig c = cfg;
    c.reversal_weight_speed = v0;
    AdaptiveController ctrl(plant, c);
    for (int k = 1; k < log.samples(); ++k) {
      const VectorX q = log.q.row(k).transpose(), qd = log.qd.row(k).transpose();
      const VectorX tau = log.tau.row(k - 1).transpose();
      EXPECT_EQ(ctrl.learn(Measurement{q, qd}, tau), Status::Ok);
    }
    return VectorX(ctrl.memory().theta().ldlt().solve(ctrl.memory().n()));
  };
  const VectorX w0 = fit(clean, 0.0), w0w = fit(clean, 0.03);
  std::printf("noise-free window fit: link %.3g / %.3g, friction %.3g / %.3g (unweighted / weighted)\n",
              relErr(w0.head(m), W.head(m)), relErr(w0w.head(m), W.head(m)), relErr(w0.tail(3 * n), W.tail(3 * n)),
              relErr(w0w.tail(3 * n), W.tail(3 * n)));
  EXPECT_LT(relErr(w0w.head(m), W.head(m)), 1e-4);
  EXPECT_LT(relErr(w0w.tail(3 * n), W.tail(3 * n)), 1e-4);
  double el = 0, elw = 0, ef = 0, efw = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const JointLog noisy = withQdNoise(clean, 1e-2, seed);
    const VectorX u = fit(noisy, 0.0), w = fit(noisy, 0.03);
    el += relErr(u.head(m), W.head(m)) / 3, elw += relErr(w.head(m), W.head(m)) / 3;
    ef += relErr(u.tail(3 * n), W.tail(3 * n)) / 3, efw += relErr(w.tail(3 * n), W.tail(3 * n)) / 3;
  }
  std::printf("q̇ noise 1e-2, window fit: link %.3g -> %.3g, friction %.3g -> %.3g with the weights\n", el, elw,
              ef, efw);
  EXPECT_LT(efw, 0.7 * ef);
  EXPECT_LT(elw, el);
}

TEST(Identification, ReplayConvergesToTheSameAndIsDeterministic) {
  const Model plant = smoothPanda();
  const BaseParameters bp = computeBaseParameters(plant);
  const VectorX W = trueW(plant, bp);
  const int m = bp.m, n = plant.dof();
  const JointLog log = simulatedLog(plant, 20.0, 30.0);
  IdentificationOptions o;
  o.tau_hold = TorqueHold::Previous;
  o.skip = 0.0;
  o.train[0] = 0.0;
  o.train[1] = 1.0;
  o.validate[0] = 0.6;
  o.validate[1] = 1.0;
  // Larger learning gains than the paper's (Γ = 2 I, κ = 10; stable with the semi-implicit law) so that the
  // 20 s of mild excitation (λ_min(Θ) ≈ 0.07, 10 candidates) converge within the 30 s hold.
  ControllerConfig cfg = ControllerConfig::paperDefaults(plant, bp.m + 3 * n);
  cfg.Gamma *= 10.0;
  cfg.kappa = 10.0;
  std::vector<double> sig;
  const ReplayResult r = replayLog(plant, log, cfg, o, [&](double, const AdaptiveController& c) {
    sig.push_back(c.memory().sigmaE());
  });
  const double el = relErr(r.W_end.head(m), W.head(m)), ef = relErr(r.W_end.tail(3 * n), W.tail(3 * n));
  std::printf("replay on the simulated log: link %.3g, friction %.3g after %.1f s, %lld selections\n", el, ef,
              r.t_end, static_cast<long long>(r.selections));
  EXPECT_LT(el, 1e-4);
  // The default per-joint weights (joint_weights: auto) count the light wrist's rows most, whose friction
  // floor on this log is 1.0e-4; without them the floor is below 1e-4 too.
  EXPECT_LT(ef, 2e-4);
  EXPECT_GT(relErr(r.W_5.head(m), W.head(m)), el);  // it was learning
  ControllerConfig unweighted = cfg;
  unweighted.joint_weights_auto = false;
  const ReplayResult ru = replayLog(plant, log, unweighted, o);
  const double elu = relErr(ru.W_end.head(m), W.head(m)), efu = relErr(ru.W_end.tail(3 * n), W.tail(3 * n));
  std::printf("without the per-joint weights: link %.3g, friction %.3g\n", elu, efu);
  EXPECT_LT(elu, 1e-4);
  EXPECT_LT(efu, 1e-4);
  const ReplayResult r2 = replayLog(plant, log, cfg, o);
  EXPECT_EQ(r2.W_end, r.W_end);  // bit for bit
  EXPECT_EQ(r2.W_10, r.W_10);
  JointLog other = log;
  other.q.conservativeResize(Eigen::NoChange, 6);
  EXPECT_THROW(replayLog(plant, other, cfg, o), std::invalid_argument);
}

TEST(Identification, RejectsBadOptionsAndRanges) {
  const Model plant = smoothPanda();
  const BaseParameters bp = computeBaseParameters(plant);
  std::vector<double> times;
  for (int k = 0; k < 3000; ++k) times.push_back(k * 1e-3);
  const JointLog log = sampledLog(plant, times);
  IdentificationOptions o;
  o.skip = 5.0;  // longer than the log
  EXPECT_THROW(identify(plant, bp, log, IdentificationMethod::Af, o), std::invalid_argument);
  o = IdentificationOptions();
  o.train[0] = 0.8;
  o.train[1] = 0.2;
  EXPECT_THROW(identify(plant, bp, log, IdentificationMethod::Af, o), std::invalid_argument);
  o = IdentificationOptions();
  o.alpha = -1;
  EXPECT_THROW(identify(plant, bp, log, IdentificationMethod::Af, o), std::invalid_argument);
  EXPECT_THROW(identificationMethodFromString("ls"), std::invalid_argument);
  EXPECT_EQ(identificationMethodFromString("idim"), IdentificationMethod::Idim);
}

TEST(ControllerLearn, RejectedInputChangesNothingAndFiltersOnlyKeepsTheEstimate) {
  const Model plant = smoothPanda();
  const int N = computeBaseParameters(plant).m + 3 * plant.dof(), n = plant.dof();
  AdaptiveController c(plant, ControllerConfig::paperDefaults(plant, N));
  VectorX q = plant.home, qd = VectorX::Constant(n, 0.3), tau = VectorX::Constant(n, 2.0);
  for (int k = 0; k < 200; ++k) {
    q += 1e-3 * qd;
    ASSERT_EQ(c.learn({q, qd}, tau), Status::Ok);
  }
  const VectorX W = c.estimate();
  const MatrixX Pf = c.filteredRegressor();
  VectorX bad = tau;
  bad[2] = NAN;
  EXPECT_EQ(c.learn({q, qd}, bad), Status::NonFinite);
  EXPECT_EQ(c.learn({q, qd}, VectorX::Zero(n - 1)), Status::BadSize);
  EXPECT_EQ(c.estimate(), W);
  EXPECT_EQ(c.filteredRegressor(), Pf);
  EXPECT_EQ(c.learn({q, qd}, tau, AdaptiveController::LearnMode::FiltersOnly), Status::Ok);
  EXPECT_EQ(c.estimate(), W);
  EXPECT_NE(c.filteredRegressor(), Pf);
}

}  // namespace
}  // namespace rclrc
