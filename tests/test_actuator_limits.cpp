// Actuator limits of the control step (ControllerConfig::saturate, torque_rate_limit): the command never
// leaves ±tau_max, its rate is bounded, what was limited is reported, and the learning uses the applied torque.
#include <gtest/gtest.h>

#include <cmath>

#include "rclrc/control/controller.hpp"
#include "rclrc/learning/filters.hpp"
#include "rclrc/model/loaders.hpp"

namespace rclrc {
namespace {

struct Arm {
  Model model = Model::panda();
  int n = model.dof();
  int N = computeBaseParameters(model).m + 3 * model.dof();
};

TEST(ActuatorLimits, CommandsStayWithinTauMaxWhateverTheGains) {
  Arm s;
  for (ControllerKind kind : {ControllerKind::Rclrc, ControllerKind::Clrc, ControllerKind::Carc, ControllerKind::SlotineLi,
                              ControllerKind::ComputedTorque, ControllerKind::Pd}) {
    ControllerConfig cfg = ControllerConfig::paperDefaults(s.model, s.N, kind);
    cfg.K_c *= 1e4;  // huge feedback on a 0.5 rad error: far beyond every limit
    if (kind == ControllerKind::ComputedTorque) cfg.Lambda *= 100.0;  // its feedback is M (2Λė + Λ²e)
    auto c = makeController(s.model, cfg);
    Command cmd(s.n);
    const VectorX q = s.model.home, qd = VectorX::Zero(s.n), qd_d = VectorX::Zero(s.n);
    const VectorX q_d = q + VectorX::Constant(s.n, 0.5);
    for (int k = 0; k < 50; ++k) {
      ASSERT_EQ(c->step({q, qd}, {q_d, qd_d, qd_d}, cmd), Status::Ok);
      for (int j = 0; j < s.n; ++j) EXPECT_LE(std::abs(cmd.tau[j]), s.model.limits.tau_max[j]) << toString(kind);
    }
    EXPECT_EQ(cmd.saturated, s.n) << toString(kind);
    // Off: the raw command.
    cfg.saturate = false;
    auto raw = makeController(s.model, cfg);
    ASSERT_EQ(raw->step({q, qd}, {q_d, qd_d, qd_d}, cmd), Status::Ok);
    EXPECT_EQ(cmd.saturated, 0);
    EXPECT_GT(cmd.tau.cwiseAbs().maxCoeff(), 100.0);
  }
}

TEST(ActuatorLimits, RateLimitBoundsTheChangeAndIsReported) {
  Arm s;
  ControllerConfig cfg = ControllerConfig::paperDefaults(s.model, s.N);
  cfg.torque_rate_limit = VectorX::Constant(s.n, 1000.0);  // the Panda's, N m/s
  AdaptiveController c(s.model, cfg);
  Command cmd(s.n);
  VectorX prev = VectorX::Zero(s.n);
  const VectorX q = s.model.home, z = VectorX::Zero(s.n), q_d = q + VectorX::Constant(s.n, 0.2);
  int limited = 0;
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(c.step({q, z}, {q_d, z, z}, cmd), Status::Ok);
    EXPECT_LE((cmd.tau - prev).cwiseAbs().maxCoeff(), 1000.0 * cfg.dt * (1 + 1e-12));
    limited += cmd.rate_limited;
    prev = cmd.tau;
  }
  EXPECT_GT(limited, 0);
  ControllerConfig bad = cfg;
  bad.torque_rate_limit = VectorX::Constant(3, 1.0);
  EXPECT_THROW(AdaptiveController(s.model, bad), std::invalid_argument);
  EXPECT_THROW(parseControllerConfig("torque_rate_limit: -1\n", s.model, s.N), LoadError);
  EXPECT_THROW(parseControllerConfig("saturate: maybe\n", s.model, s.N), LoadError);
  const ControllerConfig y = parseControllerConfig("saturate: false\ntorque_rate_limit: 500\n", s.model, s.N);
  EXPECT_FALSE(y.saturate);
  EXPECT_EQ(y.torque_rate_limit, VectorX::Constant(s.n, 500.0));
}

TEST(ActuatorLimits, TheFilteredTorqueIsTheFilteredAppliedTorque) {
  Arm s;
  ControllerConfig cfg = ControllerConfig::paperDefaults(s.model, s.N);
  cfg.filter_order = 1;
  cfg.K_c *= 1e4;
  AdaptiveController c(s.model, cfg);
  Command cmd(s.n);
  const VectorX q = s.model.home, z = VectorX::Zero(s.n), q_d = q + VectorX::Constant(s.n, 0.5);
  ASSERT_EQ(c.step({q, z}, {q_d, z, z}, cmd), Status::Ok);  // initializes the filter; command saturated
  const VectorX applied = cmd.tau;
  ASSERT_EQ(c.step({q, z}, {q_d, z, z}, cmd), Status::Ok);
  const LowPassFilter lpf(cfg.alpha, cfg.dt);
  // τ_f,1 = (1 − β) τ_0 with τ_0 the clamped command, not the raw one.
  EXPECT_LT((c.filteredTorque() - lpf.gain() * applied).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE(applied.cwiseAbs().maxCoeff(), 87.0);
}

}  // namespace
}  // namespace rclrc
