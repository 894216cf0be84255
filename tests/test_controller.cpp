// Adaptive controllers: real-time properties (no allocation, determinism, bad input), convergence and the
// Lyapunov function of NOTES §7, the explicit-vs-semi-implicit law, configuration parsing, data selection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "rclrc/control/controller.hpp"
#include "rclrc/learning/staged_cholesky.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"
#include "rclrc/simulation/simulator.hpp"
#include "test_helpers.hpp"

namespace rclrc {
namespace {

using test::bitEqual;
using test::reference;
using test::Replay;
Model pandaSmooth() { return test::smoothPanda(); }
int numParams(const Model& m) {
  return computeBaseParameters(m).m + 3 * m.dof();
}

Status stepWith(AdaptiveController& c, const VectorX& q, const VectorX& qd, const VectorX& q_d,
                const VectorX& qd_d, const VectorX& qdd_d, Command& cmd) {
  return c.step(Measurement{q, qd}, Reference{q_d, qd_d, qdd_d}, cmd);
}
Status stepWith(AdaptiveController& c, const Replay& r, Command& cmd) {
  return stepWith(c, r.q, r.qd, r.q_d, r.qd_d, r.qdd_d, cmd);
}

ControllerConfig configFor(const Model& m, ControllerKind kind) {
  ControllerConfig c = ControllerConfig::paperDefaults(m, numParams(m), kind);
  c.tau_d = 4.0;  // the window fills and slides within the test
  return c;
}

class AdaptiveKinds : public ::testing::TestWithParam<ControllerKind> {};

TEST_P(AdaptiveKinds, NoAllocAfterWarmUp) {
  const Model m = pandaSmooth();
  AdaptiveController ctrl(m, configFor(m, GetParam()));
  Replay r(m);
  Command cmd(m.dof());
  int k = 0;
  for (; k < 1000; ++k) {
    r.at(k);
    ASSERT_EQ(stepWith(ctrl, r, cmd), Status::Ok);
  }
  const std::int64_t adopted0 = ctrl.adoptedSelection(), certified0 = ctrl.memory().certified();
  long allocations = 0;
  bool ok = true, rejected = true;
  int by_inverse = 0;  // steps whose law solved through L⁻¹ (inside the guard: forming it allocates nothing)
  VectorX fast_qd = r.qd, huge_qdd = r.qdd_d;
  {
    test::AllocGuard guard;
    for (; k < 13000; ++k) {
      r.at(k);
      ok = ok && stepWith(ctrl, r, cmd) == Status::Ok;
      by_inverse += ctrl.solvesByInverse();
      if (k % 997 == 0) {  // the rejection paths allocate nothing either
        fast_qd = r.qd;
        fast_qd[1] = 1e6;
        huge_qdd.setConstant(1.7e308);
        rejected = rejected && stepWith(ctrl, r.q, fast_qd, r.q_d, r.qd_d, r.qdd_d, cmd) == Status::OutOfRange &&
                   stepWith(ctrl, r.q, r.qd, r.q_d, r.qd_d, huge_qdd, cmd) == Status::NonFiniteResult;
      }
    }
    allocations = guard.count();
  }
  EXPECT_TRUE(ok);
  EXPECT_TRUE(rejected);
  EXPECT_EQ(allocations, 0) << toString(GetParam());
  EXPECT_TRUE(ctrl.estimate().allFinite());
  if (GetParam() == ControllerKind::Rclrc || GetParam() == ControllerKind::Clrc) {
    EXPECT_GT(ctrl.memory().selectionVersion(), 0);
    EXPECT_EQ(ctrl.memory().windowSteps() <= 4000, true);
    // Inside the guard: checks passed the Cholesky certificate, and new Θ_e were refactored (in stages) and
    // adopted by the law.
    EXPECT_GT(ctrl.memory().certified(), certified0);
    EXPECT_GT(ctrl.adoptedSelection(), adopted0);
    if (StagedCholesky(8, 1, 8, true).inverseStages() > 0) {
      EXPECT_GT(by_inverse, 0);
    }
  }
}

// A new Θ_e is used by the law exactly spread_steps periods after the period that selected it (its
// factorization runs in the periods in between); with spread_steps = 1 in the next period.
TEST(AdaptiveController, NewThetaEAdoptedAfterSpreadSteps) {
  const Model m = pandaSmooth();
  for (const int spread : {1, 4}) {
    ControllerConfig c = configFor(m, ControllerKind::Rclrc);
    c.spread_steps = spread;
    AdaptiveController ctrl(m, c);
    Replay r(m);
    Command cmd(m.dof());
    std::int64_t waiting = -1;  // a selection not adopted yet
    int since = 0, adoptions = 0;
    // After adoption, the factor in use forms L⁻¹ (where the AVX2 kernels can) in the periods with neither a
    // newer selection nor a spread check in progress; the solve then goes through it.
    const bool inverse = StagedCholesky(8, 1, 8, true).inverseStages() > 0;
    int since_adopt = -1, by_inverse = 0;
    for (int k = 0; k < 8000; ++k) {
      r.at(k);
      const std::int64_t v0 = ctrl.memory().selectionVersion();
      const bool was_adopted = ctrl.adoptedSelection() >= 0, was_by_inverse = ctrl.solvesByInverse();
      ASSERT_EQ(stepWith(ctrl, r, cmd), Status::Ok);
      const std::int64_t v = ctrl.memory().selectionVersion();
      if (!was_adopted) {  // before IE and the first step after it (factored in full at once)
        if (ctrl.adoptedSelection() >= 0) {
          EXPECT_EQ(ctrl.adoptedSelection(), v);
        }
        continue;
      }
      if (waiting >= 0) {
        ++since;
        if (since < spread) {
          EXPECT_LT(ctrl.adoptedSelection(), waiting) << "step " << k;
        } else {
          EXPECT_EQ(ctrl.adoptedSelection(), waiting) << "step " << k;
          EXPECT_FALSE(ctrl.solvesByInverse()) << "step " << k;  // a fresh factor
          waiting = -1;
          ++adoptions;
          since_adopt = 0;
        }
      } else if (since_adopt >= 0) {  // once formed, L⁻¹ stays in use until the next adoption
        if (since_adopt++ > 0 && was_by_inverse) {
          EXPECT_TRUE(ctrl.solvesByInverse()) << "step " << k;
        }
        if (!inverse) {
          EXPECT_FALSE(ctrl.solvesByInverse());
        }
        by_inverse += ctrl.solvesByInverse();
      }
      if (v != v0) {
        since_adopt = -1;
        ASSERT_EQ(waiting, -1) << "a selection while another is being factored (step " << k << ")";
        waiting = v;
        since = 0;
      }
    }
    EXPECT_GT(adoptions, 50) << spread;
    if (inverse) {
      EXPECT_GT(by_inverse, 1000) << spread;
    }
  }
}

TEST_P(AdaptiveKinds, DeterministicBitIdentical) {
  const Model m = pandaSmooth();
  AdaptiveController a(m, configFor(m, GetParam())), b(m, configFor(m, GetParam()));
  Replay r(m);
  Command ca(m.dof()), cb(m.dof());
  for (int k = 0; k < 3000; ++k) {
    r.at(k);
    stepWith(a, r, ca);
    stepWith(b, r, cb);
    ASSERT_TRUE(bitEqual(ca.tau, cb.tau)) << "step " << k;
    ASSERT_TRUE(bitEqual(a.estimate(), b.estimate())) << "step " << k;
  }
  // reset() returns to the initial behaviour.
  a.reset();
  AdaptiveController c(m, configFor(m, GetParam()));
  Command cc(m.dof());
  for (int k = 0; k < 500; ++k) {
    r.at(k);
    stepWith(a, r, ca);
    stepWith(c, r, cc);
  }
  EXPECT_TRUE(bitEqual(ca.tau, cc.tau));
  EXPECT_TRUE(bitEqual(a.estimate(), c.estimate()));
}

TEST_P(AdaptiveKinds, CommandIsTheFormedRegressorTimesTheEstimate) {
  // The step forms no regressor (controlProducts, O(n)); its command must still be K_c e_s + Y Ŵ with Y =
  // [Φ(q, q̇, q̇_r, q̈_r) P_m, Φ_fric(q̇)] of the step's own sample and Ŵ the estimate before it, and (Slotine–Li:
  // no memory term) its update Γ⁻¹(Ŵ⁺ − Ŵ) = T Yᵀ e_s. Checked against regressorMatrix(), which forms Y.
  const Model m = pandaSmooth();
  ControllerConfig cfg = configFor(m, GetParam());
  cfg.saturate = false;  // the replayed states are not the closed loop's: the raw command is compared
  cfg.projection_scale = 0.0;  // and the raw update
  AdaptiveController a(m, cfg);
  Replay r(m);
  Command ca(m.dof());
  int checked = 0;
  for (int k = 0; k < 6000; ++k) {
    r.at(k);
    const VectorX W = a.estimate();
    ASSERT_EQ(stepWith(a, r, ca), Status::Ok);
    if (k % 500 != 7) continue;
    const MatrixX& Y = a.regressorMatrix();
    // Y itself: controlRegressor at the step's (q, q̇, q̇_r, q̈_r).
    const VectorX e = r.q_d - r.q, ed = r.qd_d - r.qd;
    const VectorX qr_d = r.qd_d + cfg.Lambda.cwiseProduct(e), qr_dd = r.qdd_d + cfg.Lambda.cwiseProduct(ed);
    MatrixX Yref(m.dof(), a.numParameters());
    RegressorData rd(m);
    controlRegressor(m, rd, a.baseParameters(), r.q, r.qd, qr_d, qr_dd, Yref);
    ASSERT_TRUE(bitEqual(Y, Yref)) << k;
    const VectorX es = a.slidingError();
    const VectorX expect = cfg.K_c.cwiseProduct(es) + Y * W;
    EXPECT_LT((ca.tau - expect).cwiseAbs().maxCoeff(), 1e-12 * (Y.cwiseAbs() * W.cwiseAbs()).maxCoeff()) << k;
    if (GetParam() == ControllerKind::SlotineLi) {
      const VectorX step = cfg.Gamma.llt().solve(a.estimate() - W) / cfg.dt, g = Y.transpose() * es;
      EXPECT_LT((step - g).cwiseAbs().maxCoeff(), 1e-6 * g.cwiseAbs().maxCoeff()) << k;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 12);
}

TEST_P(AdaptiveKinds, BadInputLeavesStateUnchanged) {
  const Model m = pandaSmooth();
  const int n = m.dof();
  AdaptiveController a(m, configFor(m, GetParam())), ref(m, configFor(m, GetParam()));
  Replay r(m);
  Command ca(n), cr(n);
  int k = 0;
  auto valid = [&](int steps) {
    for (int i = 0; i < steps; ++i, ++k) {
      r.at(k);
      ASSERT_EQ(stepWith(a, r, ca), Status::Ok);
      ASSERT_EQ(stepWith(ref, r, cr), Status::Ok);
      ASSERT_TRUE(bitEqual(ca.tau, cr.tau)) << "step " << k;
      ASSERT_TRUE(bitEqual(a.estimate(), ref.estimate())) << "step " << k;
    }
  };
  valid(1500);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  // Bad inputs: NaN, -Inf, a wrong size in each of the five inputs; and finite but implausible or overflowing
  // ones (issue #13): a measured speed beyond qd_bound, refused before anything changes (OutOfRange), and a
  // reference acceleration that overflows the torque, caught by the step's own checks (NonFiniteResult).
  struct Case {
    int which, bad;
    Status expected;
  };
  std::vector<Case> bad_cases;
  for (int which = 0; which < 5; ++which)
    for (int bad = 0; bad < 3; ++bad) bad_cases.push_back({which, bad, bad == 2 ? Status::BadSize : Status::NonFinite});
  for (int j : {0, 3, n - 1}) bad_cases.push_back({j, 3, Status::OutOfRange});
  for (int j : {0, 3, n - 1}) bad_cases.push_back({j, 4, Status::NonFiniteResult});
  int cases = 0, mid_check = 0;
  for (const Case& c : bad_cases) {
    // Every other case lands inside a running spread check (rclrc, clrc), when there is one.
    for (int i = 0; i < 60 && cases % 2 == 0 && !a.memory().evaluating(); ++i) valid(1);
    r.at(k);
    VectorX v[5] = {r.q, r.qd, r.q_d, r.qd_d, r.qdd_d};
    if (c.bad == 0) v[c.which][c.which % n] = nan;
    if (c.bad == 1) v[c.which][(c.which + 3) % n] = -inf;
    if (c.bad == 2) v[c.which].resize(n - 1);
    if (c.bad == 3) v[1][c.which] = (c.which % 2 ? -1.0 : 1.0) * 1e6;  // the q̇ = 1e6
    if (c.bad == 4) v[4].setConstant(1.7e308);
    const VectorX W = a.estimate(), tf = a.filteredTorque(), last = ca.tau, es = a.slidingError();
    const MatrixX Pf = a.filteredRegressor(), Th = a.memory().theta(), The = a.memory().thetaE();
    const MatrixX Y = a.regressorMatrix();
    const double se = a.memory().sigmaE();
    const auto pushes = a.memory().pushes();
    mid_check += a.memory().evaluating() ? 1 : 0;  // a spread check in progress must survive it too
    const Status st = stepWith(a, v[0], v[1], v[2], v[3], v[4], ca);
    EXPECT_EQ(st, c.expected) << c.which << "/" << c.bad;
    EXPECT_TRUE(bitEqual(ca.tau, last));
    EXPECT_TRUE(bitEqual(a.estimate(), W));
    EXPECT_TRUE(bitEqual(a.filteredRegressor(), Pf));
    EXPECT_TRUE(bitEqual(a.filteredTorque(), tf));
    EXPECT_TRUE(bitEqual(a.memory().theta(), Th));
    EXPECT_TRUE(bitEqual(a.memory().thetaE(), The));
    EXPECT_TRUE(bitEqual(a.slidingError(), es));
    EXPECT_TRUE(bitEqual(a.regressorMatrix(), Y));
    const double se2 = a.memory().sigmaE();
    EXPECT_EQ(std::memcmp(&se, &se2, sizeof(double)), 0);
    EXPECT_EQ(a.memory().pushes(), pushes);
    ++cases;
    valid(37);  // the next valid steps equal those of a controller that never saw the bad input
  }
  // cmd.tau of the wrong size: error, and it is left untouched.
  Command small(n - 2);
  small.tau.setConstant(3.0);
  r.at(k);
  EXPECT_EQ(stepWith(a, r, small), Status::BadSize);
  EXPECT_TRUE((small.tau.array() == 3.0).all());
  valid(20);
  EXPECT_EQ(cases, 21);
  if (GetParam() == ControllerKind::Rclrc || GetParam() == ControllerKind::Clrc) {
    EXPECT_GT(mid_check, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, AdaptiveKinds,
                         ::testing::Values(ControllerKind::Rclrc, ControllerKind::Clrc,
                                           ControllerKind::SlotineLi, ControllerKind::Carc),
                         [](const auto& param_info) { return std::string(toString(param_info.param)); });

// Closed loop on a plant with the controller's exact structure. Records ‖W̃‖ and V = ½e_sᵀMe_s + ½W̃ᵀΓ⁻¹W̃.
struct ClosedLoop {
  std::vector<double> t, Wt, V, track;
  bool finite = true;
  double max_W = 0.0;
};
ClosedLoop runClosedLoop(const Model& plant, const ControllerConfig& cfg, double duration, int substeps,
                         double amp, double stop_norm = 1e300) {
  const int n = plant.dof();
  AdaptiveController ctrl(plant, cfg);
  const VectorX W = ctrl.trueParameters(plant);
  const MatrixX Ginv = cfg.Gamma.inverse();
  Simulator sim(plant, SimulatorOptions{cfg.dt, substeps, 0.0, 0.0, 1});
  VectorX q_d(n), qd_d(n), qdd_d(n);
  reference(plant, 0.0, q_d, qd_d, qdd_d, amp);
  sim.reset(q_d, qd_d);
  Data data(plant);
  Command cmd(n);
  ClosedLoop out;
  const int steps = static_cast<int>(std::lround(duration / cfg.dt));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * cfg.dt;
    reference(plant, t, q_d, qd_d, qdd_d, amp);
    // A diverging law can drive the plant to Inf/NaN; the controller then rejects the measurement (status)
    // and holds Ŵ, so the status is part of "finite".
    const Status st = ctrl.step(Measurement{sim.q(), sim.qd()}, Reference{q_d, qd_d, qdd_d}, cmd);
    const VectorX Wt = ctrl.estimate() - W;
    const VectorX es = (qd_d - sim.qd()) + cfg.Lambda.cwiseProduct(q_d - sim.q());
    const MatrixX& M = crba(plant, data, sim.q());
    out.finite = out.finite && st == Status::Ok && ctrl.estimate().allFinite() && cmd.tau.allFinite();
    out.max_W = std::max(out.max_W, ctrl.estimate().norm());
    if (k % 10 == 0) {
      out.t.push_back(t);
      out.Wt.push_back(Wt.norm());
      out.V.push_back(0.5 * es.dot(M * es) + 0.5 * Wt.dot(Ginv * Wt));
      out.track.push_back((q_d - sim.q()).norm());
    }
    if (!out.finite || out.max_W > stop_norm) break;
    sim.step(cmd.tau);
  }
  return out;
}

TEST(AdaptiveController, ParameterConvergenceAndLyapunov) {
  Model plant = test::randomChain(2, 3, false);
  plant.friction.viscous = VectorX::Constant(2, 0.4);
  plant.friction.coulomb = VectorX::Constant(2, 0.3);
  plant.friction.offset = VectorX::Constant(2, 0.1);
  plant.friction.smoothing = VectorX::Constant(2, 0.05);
  plant.finalize();
  const int N = numParams(plant);
  ControllerConfig cfg = ControllerConfig::paperDefaults(plant, N, ControllerKind::Rclrc);
  cfg.tau_d = 4.0;
  cfg.Gamma = 20.0 * MatrixX::Identity(N, N);
  cfg.kappa = 1.0;
  const ClosedLoop r = runClosedLoop(plant, cfg, 15.0, 10, 1.0);
  ASSERT_TRUE(r.finite);
  const double first = r.Wt.front(), last = r.Wt.back();
  std::printf("2-DoF chain, N = %d: |W~| %.3e -> %.3e, V %.3e -> %.3e\n", N, first, last, r.V.front(),
              r.V.back());
  EXPECT_LT(last, 1e-2 * first);
  // V non-increasing over 0.1 s windows after the first second, while V is above the floor set by the
  // O(T²) residual of the filtered identity (1e-4 V(0)); below it V only has to stay there.
  double worst = 0.0, late_max = 0.0;
  int windows = 0;
  for (std::size_t i = 0; i + 10 < r.V.size(); ++i) {
    if (r.t[i] < 1.0) continue;
    if (r.V[i] > 1e-4 * r.V.front()) {
      worst = std::max(worst, (r.V[i + 10] - r.V[i]) / r.V[i]);
      ++windows;
    } else {
      late_max = std::max(late_max, r.V[i + 10]);
    }
  }
  std::printf(
      "largest relative increase of V over 0.1 s (%d windows above the floor): %.3e; max V below: %.3e\n",
      windows, worst, late_max);
  EXPECT_GT(windows, 100);
  EXPECT_LE(late_max, 1e-4 * r.V.front());
  EXPECT_LE(worst, 1e-3);
}

TEST(AdaptiveController, ExplicitEulerDivergesSemiImplicitStaysBounded) {
  const Model plant = pandaSmooth();
  ControllerConfig cfg = ControllerConfig::paperDefaults(plant, numParams(plant), ControllerKind::Rclrc);
  cfg.check_every = 10;
  // Unweighted rows, as in the paper: with the per-joint weights (the wrist's ω_7 = 2.2e4) the explicit law's
  // run with the projection does not stay finite either (measured).
  cfg.joint_weights_auto = false;
  ControllerConfig ex = cfg;
  ex.explicit_update = true;
  ex.projection_scale = 0.0;  // the paper's law, without the safeguard
  ControllerConfig exp = ex;
  exp.projection_scale = cfg.projection_scale;
  const double duration = 20.0;
  const ClosedLoop e = runClosedLoop(plant, ex, duration, 5, 0.5, 1e6);
  const ClosedLoop ep = runClosedLoop(plant, exp, duration, 5, 0.5, 1e6);
  const ClosedLoop s = runClosedLoop(plant, cfg, duration, 5, 0.5, 1e6);
  std::printf(
      "explicit: max |W| %.3e (stopped at t = %.2f s); with the projection: max |W| %.3e; semi-implicit: max "
      "|W| %.3e, final tracking %.3e\n",
      e.max_W, e.t.back(), ep.max_W, s.max_W, s.track.back());
  EXPECT_TRUE(!e.finite || e.max_W > 1e6);
  // The projection keeps even the divergent explicit law's estimate in its ball (docs/safeguards.md).
  EXPECT_TRUE(ep.finite);
  EXPECT_LT(ep.max_W, 1e3);
  EXPECT_TRUE(s.finite);
  EXPECT_LT(s.max_W, 1e3);
  EXPECT_LT(s.track.back(), 0.05);
}

TEST(ControllerConfig, BadGainsNameTheField) {
  const Model m = Model::panda();
  const int N = numParams(m);
  auto expectError = [&](const std::string& yaml, const std::string& field) {
    try {
      parseControllerConfig(yaml, m, N, "cfg.yaml");
      ADD_FAILURE() << "no error for: " << yaml;
    } catch (const LoadError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.yaml"), std::string::npos) << e.what();
    }
  };
  expectError("alpha: 0", "alpha");
  expectError("alpha: -1", "alpha");
  expectError("K_c: [1, 2, 3]", "K_c");
  expectError("Gamma: -0.2", "Gamma");
  std::string nonspd = "Gamma: [";
  for (int i = 0; i < N; ++i) nonspd += (i ? ", " : "") + std::string(i == 5 ? "-1" : "1");
  expectError(nonspd + "]", "Gamma");
  expectError("gamma: 0.2", "gamma");
  expectError("update: implicit", "update");
  expectError("controller: foo", "controller");
  expectError("spread_steps: 0", "spread_steps");
  expectError("spread_steps: 2.5", "spread_steps");
  expectError("iterations_per_step: -1", "iterations_per_step");
  expectError("max_iterations: 0", "max_iterations");
  // Numerical ranges (issue #13: these were accepted and gave NaN torques with Status::Ok).
  expectError("Lambda: 1e9", "Lambda[0]");
  expectError("Gamma: 1e300", "Gamma");
  expectError("Gamma: 1e-12", "Gamma");
  expectError("kappa: 1e300", "kappa");
  expectError("K_c: 1e9", "K_c[0]");
  expectError("W0: 1e300", "W0");
  expectError("qd_bound: -1", "qd_bound");
  expectError("qd_bound: [1, 2]", "qd_bound");
  expectError("projection_scale: -1", "projection_scale");
  expectError("projection_scale: .nan", "projection_scale");
  EXPECT_EQ(parseControllerConfig("projection_scale: 0", m, N).projection_scale, 0.0);
  EXPECT_EQ(parseControllerConfig("qd_bound: 3", m, N).qd_bound[6], 3.0);
  EXPECT_EQ(parseControllerConfig("spread_steps: 6\niterations_per_step: 0", m, N).spread_steps, 6);
  EXPECT_EQ(parseControllerConfig("iterations_per_step: 0", m, N).iterations_per_step, 0);

  ControllerConfig c = parseControllerConfig("Gamma: 0.5\nK_c: 7\nLambda: [1, 2, 3, 4, 5, 6, 7]", m, N);
  EXPECT_TRUE(c.Gamma.isApprox(0.5 * MatrixX::Identity(N, N)));
  EXPECT_TRUE((c.K_c.array() == 7.0).all());
  EXPECT_EQ(c.Lambda[6], 7.0);
  std::string diag = "Gamma: [", full = "Gamma:\n";
  for (int i = 0; i < N; ++i) {
    diag += (i ? ", " : "") + std::to_string(i + 1);
    full += "  - [";
    for (int j = 0; j < N; ++j)
      full += (j ? ", " : "") + std::string(i == j ? "2" : (std::abs(i - j) == 1 ? "0.5" : "0"));
    full += "]\n";
  }
  c = parseControllerConfig(diag + "]\nupdate: explicit", m, N);
  EXPECT_EQ(c.Gamma(N - 1, N - 1), N);
  EXPECT_EQ(c.Gamma(0, 1), 0.0);
  EXPECT_TRUE(c.explicit_update);
  c = parseControllerConfig(full, m, N);
  EXPECT_EQ(c.Gamma(3, 4), 0.5);
  EXPECT_EQ(c.Gamma(3, 3), 2.0);
  AdaptiveController ok(m, c);
  EXPECT_EQ(ok.numParameters(), N);
}

// At stand-still (‖q̇‖ < accept_min_speed) Θ_e is not replaced, although λ_min(Θ_k) keeps growing.
TEST(AdaptiveController, NoSelectionAtStandStill) {
  const Model m = pandaSmooth();
  auto run = [&](double min_speed) {
    ControllerConfig c = ControllerConfig::paperDefaults(m, numParams(m), ControllerKind::Rclrc);
    c.accept_min_speed = min_speed;
    AdaptiveController ctrl(m, c);
    Replay r(m);
    Command cmd(m.dof());
    for (int k = 0; k < 3000; ++k) {
      r.at(k);
      stepWith(ctrl, r, cmd);
    }
    // A check started while moving may complete a few steps later (spread_steps): let it, so that only
    // checks that start at stand-still are counted below.
    int k = 3000;
    for (; ctrl.memory().evaluating() && k < 3100; ++k) {
      r.at(k);
      stepWith(ctrl, r, cmd);
    }
    EXPECT_FALSE(ctrl.memory().evaluating());
    const auto version = ctrl.memory().selectionVersion();
    const double sigma = ctrl.memory().sigmaE();
    const VectorX q = r.q, zero = VectorX::Zero(m.dof());
    for (int i = 0; i < 2000; ++i) stepWith(ctrl, q, zero, q, zero, zero, cmd);
    return std::pair{ctrl.memory().selectionVersion() - version, ctrl.memory().sigmaE() - sigma};
  };
  const auto gated = run(0.05), ungated = run(0.0);
  std::printf("selections at stand-still: gated %lld, ungated %lld (sigma_e +%.3e)\n",
              static_cast<long long>(gated.first), static_cast<long long>(ungated.first), ungated.second);
  EXPECT_EQ(gated.first, 0);
  EXPECT_EQ(gated.second, 0.0);
  EXPECT_GT(ungated.first, 0);
}

}  // namespace
}  // namespace rclrc

namespace rclrc {
namespace {

// The AdaptiveController validates before it allocates: dt = 1e-7 was a bare std::bad_alloc from the
// excitation memory; a W0 outside the projection ball is refused.
TEST(AdaptiveController, ConfigErrorsBeforeAllocation) {
  const Model m = Model::panda();
  ControllerConfig c = configFor(m, ControllerKind::Rclrc);
  c.dt = 1e-7;
  c.tau_d = 30.0;
  try {
    AdaptiveController a(m, c);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tau_d"), std::string::npos) << e.what();
  }
  c = configFor(m, ControllerKind::Rclrc);
  AdaptiveController a(m, c);
  c.W0 = a.projectionCenter() * (1.0 + 1.01 * c.projection_scale);  // outside the ball by 1 %
  EXPECT_THROW(AdaptiveController(m, c), std::invalid_argument);
  c.projection_scale = 0.0;
  EXPECT_NO_THROW(AdaptiveController(m, c));
  // The default speed bound: 10 × the Panda's velocity limits.
  EXPECT_TRUE(a.speedBound().isApprox(10.0 * m.limits.qd_max));
}

// learn() (logs): a sample whose filtered regressor overflows is refused by the filter check before the
// memory sees it (qd_bound raised so that the speed check lets it through).
TEST(AdaptiveController, OverflowingSampleRefusedBeforeTheMemory) {
  const Model m = pandaSmooth();
  const int n = m.dof();
  ControllerConfig c = configFor(m, ControllerKind::Rclrc);
  c.qd_bound = VectorX::Constant(n, 1e300);
  AdaptiveController a(m, c), twin(m, c);
  Replay r(m);
  const VectorX tau = VectorX::Constant(n, 1.0);
  for (int k = 0; k < 800; ++k) {
    r.at(k);
    ASSERT_EQ(a.learn({r.q, r.qd}, tau), Status::Ok);
    ASSERT_EQ(twin.learn({r.q, r.qd}, tau), Status::Ok);
  }
  for (const double v : {1e160, -1e200}) {
    VectorX qd = r.qd;
    qd[2] = v;  // Φ2 ~ q̇²: Inf
    const auto pushes = a.memory().pushes();
    EXPECT_EQ(a.learn({r.q, qd}, tau), Status::NonFiniteResult);
    EXPECT_EQ(a.learn({r.q, qd}, tau, AdaptiveController::LearnMode::FiltersOnly), Status::NonFiniteResult);
    EXPECT_EQ(a.memory().pushes(), pushes);
    EXPECT_TRUE(bitEqual(a.filteredRegressor(), twin.filteredRegressor()));
  }
  for (int k = 800; k < 900; ++k) {  // and then learns on exactly as the twin that never saw them
    r.at(k);
    ASSERT_EQ(a.learn({r.q, r.qd}, tau), Status::Ok);
    ASSERT_EQ(twin.learn({r.q, r.qd}, tau), Status::Ok);
    ASSERT_TRUE(bitEqual(a.estimate(), twin.estimate())) << k;
  }
}

// The safeguard (issue #13, item 7): measurements with a constant 0.5 rad error — finite, but no plant
// could produce them — make the estimate drift; projection keeps it in its ball at every step, while
// without it (projection_scale 0, the paper's law) carc leaves the ball.
TEST(AdaptiveController, ProjectionKeepsTheEstimateInItsBall) {
  const Model m = pandaSmooth();
  const int n = m.dof();
  double max_free = 0.0;
  for (const ControllerKind kind : {ControllerKind::Rclrc, ControllerKind::Carc}) {
    for (const double scale : {5.0, 0.0}) {
      ControllerConfig c = configFor(m, kind);
      c.projection_scale = scale;
      AdaptiveController a(m, c);
      const double R = AdaptiveController(m, configFor(m, kind)).projectionRadius();  // the default ball
      Replay r(m);
      Command cmd(n);
      double worst = 0.0;
      const int steps = 80000;  // 80 s
      for (int k = 0; k < steps; ++k) {
        r.at(k);
        const VectorX q = r.q_d.array() - 0.5;
        ASSERT_EQ(stepWith(a, q, r.qd_d, r.q_d, r.qd_d, r.qdd_d, cmd), Status::Ok) << k;
        worst = std::max(worst, a.projectionDistance());
      }
      std::printf("%s, projection_scale %.0f: max ||W - W_nom||_Gamma^-1 = %.4g (ball radius %.4g), %lld projections\n",
                  toString(kind), scale, worst, R, static_cast<long long>(a.projections()));
      if (scale > 0) {
        EXPECT_LE(worst, R * (1.0 + 1e-9));
        EXPECT_GT(a.projections(), 0);
        EXPECT_TRUE(a.estimate().allFinite());
      } else {
        EXPECT_EQ(a.projections(), 0);
        if (kind == ControllerKind::Carc) max_free = worst / R;
      }
    }
  }
  EXPECT_GT(max_free, 1.0);  // without the safeguard, carc's estimate leaves the ball
}

// Issue #13, item 8: whatever the (valid) gains and the finite inputs, every command is finite and within
// ±tau_max, whether the step succeeds or rejects its input.
TEST(AdaptiveController, CommandsStayWithinTheLimits) {
  const Model m = pandaSmooth();
  const int n = m.dof();
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int ok = 0, rejected = 0;
  for (const ControllerKind kind : {ControllerKind::Rclrc, ControllerKind::Clrc, ControllerKind::SlotineLi,
                                    ControllerKind::Carc}) {
    ControllerConfig c = configFor(m, kind);
    c.K_c.setConstant(1e6);  // the largest accepted gains
    c.Lambda.setConstant(1.0 / c.dt);
    c.Gamma *= 1e6 / c.Gamma(0, 0);
    c.kappa = 1e6;
    AdaptiveController a(m, c);
    Command cmd(n);
    VectorX q(n), qd(n), q_d(n), qd_d(n), qdd_d(n);
    for (int k = 0; k < 3000; ++k) {
      const double scale = std::pow(10.0, 6.0 * (u(rng) + 1.0) - 3.0);  // 1e-3 … 1e9
      for (int j = 0; j < n; ++j) {
        q[j] = m.home[j] + scale * 1e-3 * u(rng);
        qd[j] = std::min(scale, 100.0) * u(rng);  // beyond qd_bound at times
        q_d[j] = m.home[j] + u(rng);
        qd_d[j] = scale * u(rng);
        qdd_d[j] = scale * scale * u(rng);
      }
      const Status st = stepWith(a, q, qd, q_d, qd_d, qdd_d, cmd);
      (st == Status::Ok ? ok : rejected) += 1;
      ASSERT_TRUE(cmd.tau.allFinite()) << toString(kind) << " step " << k;
      ASSERT_TRUE((cmd.tau.array().abs() <= m.limits.tau_max.array()).all()) << toString(kind) << " step " << k;
      ASSERT_TRUE(a.estimate().allFinite());
    }
  }
  std::printf("%d steps accepted, %d rejected\n", ok, rejected);
  EXPECT_GT(ok, 0);
}

// Every controller config shipped under docs/ loads over the paper's defaults for the Panda (the figures that
// name them are reproducible), and every --config a sweep grid there names exists.
TEST(AdaptiveController, ShippedConfigFilesLoad) {
  namespace fs = std::filesystem;
  const fs::path root(RCLRC_SOURCE_DIR);
  const Model m = Model::panda();
  const int N = numParams(m);
  const std::regex config_arg("\"--config\",\\s*\"([^\"]+)\"");
  int configs = 0, grids = 0;
  for (const char* dir : {"docs/robustness", "docs/payload"}) {
    for (const fs::directory_entry& e : fs::directory_iterator(root / dir)) {
      if (e.path().extension() != ".yaml") continue;
      std::ifstream in(e.path());
      std::stringstream text;
      text << in.rdbuf();
      const std::string body = text.str();
      if (body.find("\nvary:") != std::string::npos) {  // a sweep grid
        ++grids;
        for (std::sregex_iterator it(body.begin(), body.end(), config_arg), end; it != end; ++it)
          EXPECT_TRUE(fs::is_regular_file(root / (*it)[1].str())) << e.path() << " names " << (*it)[1];
        continue;
      }
      ++configs;
      EXPECT_NO_THROW(loadControllerConfig(e.path().string(), m, N)) << e.path();
    }
  }
  EXPECT_GT(configs, 20);
  EXPECT_GT(grids, 20);
}

}  // namespace
}  // namespace rclrc
