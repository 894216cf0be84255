// Filtered identity Φ_f W = τ_f of the acceleration-free filtered regressor (NOTES §5) and the DDF baseline.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/learning/filtered_regressor.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/simulation/simulator.hpp"
#include "test_helpers.hpp"

namespace rclrc {
namespace {

VectorX trueW(const Model& plant, const BaseParameters& bp) {
  VectorX W(bp.m + 3 * plant.dof());
  W << bp.P_p * plant.linkParameters(), plant.frictionParameters();
  return W;
}

// Smooth multi-sine joint trajectory (rad, rad/s).
void smoothState(const Model& model, double t, VectorX& q, VectorX& qd) {
  for (int j = 0; j < model.dof(); ++j) {
    const double w1 = 0.7 + 0.23 * j, w2 = 1.9 + 0.11 * j;
    q[j] = model.home[j] + 0.6 * std::sin(w1 * t + 0.3 * j) + 0.2 * std::cos(w2 * t);
    qd[j] = 0.6 * w1 * std::cos(w1 * t + 0.3 * j) - 0.2 * w2 * std::sin(w2 * t);
  }
}

// (a) Data obeying the discrete momentum balance satisfy the identity to rounding.
void checkDiscreteBalance(Model model, double tol) {
  const int n = model.dof();
  model.finalize();
  const BaseParameters bp = computeBaseParameters(model);
  const VectorX W = trueW(model, bp), Wl = model.linkParameters(), Wf = model.frictionParameters();
  const double T = 1e-3;
  const int steps = 3000;
  RegressorData rd(model);
  std::vector<VectorX> q(steps + 1, VectorX(n)), qd(steps + 1, VectorX(n)), p(steps + 1), f(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    smoothState(model, k * T, q[k], qd[k]);
    momentumRegressors(model, rd, q[k], qd[k]);
    p[k] = rd.Y1 * Wl;
    // f = Φ2 W − Φ_G W − Φ_fric W_fric (the non-inertial terms of the balance).
    f[k] = rd.Y2 * Wl - rd.YG * Wl - frictionRegressor(model, rd, qd[k]) * Wf;
  }
  AccelerationFreeFilteredRegressor filt(model, bp, 5.0, T);
  VectorX tau_prev = VectorX::Zero(n);
  double worst = 0.0;
  for (int k = 0; k <= steps; ++k) {
    filt.update(q[k], qd[k], tau_prev);
    const VectorX r = filt.phiF() * W - filt.tauF();
    if (k > 0) worst = std::max(worst, r.lpNorm<Eigen::Infinity>() / filt.tauF().lpNorm<Eigen::Infinity>());
    // τ_k from p_{k+1} − p_k = T(τ_k + ½(f_k + f_{k+1})).
    if (k < steps) tau_prev = (p[k + 1] - p[k]) / T - 0.5 * (f[k] + f[k + 1]);
  }
  std::printf("discrete-balance relative residual (n = %d): %.3e\n", n, worst);
  EXPECT_LE(worst, tol);
}

TEST(FilteredRegressor, DiscreteMomentumBalancePanda) {
  Model m = Model::panda();
  m.friction.smoothing = VectorX::Constant(m.dof(), 0.01);
  checkDiscreteBalance(m, 1e-12);
}

TEST(FilteredRegressor, DiscreteMomentumBalanceRandomChain) {
  Model m = test::randomChain(4, 7, true);
  m.friction.viscous = VectorX::Constant(4, 0.3);
  m.friction.coulomb = VectorX::Constant(4, 0.5);
  m.friction.offset = VectorX::Constant(4, -0.1);
  m.friction.smoothing = VectorX::Constant(4, 0.05);
  checkDiscreteBalance(m, 1e-12);
}

// (b) Simulated Panda at 1 kHz (RK4, torque held), computed-torque-plus-PD tracking of a smooth reference.
struct Residuals {
  double af = 0.0, ddf = 0.0;
};
Residuals simulatedResiduals(Model plant, int substeps) {
  plant.finalize();
  const int n = plant.dof();
  const BaseParameters bp = computeBaseParameters(plant);
  const VectorX W = trueW(plant, bp);
  const double T = 1e-3;
  Simulator sim(plant, SimulatorOptions{T, substeps, 0.0, 0.0, 1});
  VectorX q0(n), qd0(n);
  smoothState(plant, 0.0, q0, qd0);
  sim.reset(q0, qd0);
  Data data(plant);
  AccelerationFreeFilteredRegressor af(plant, bp, 5.0, T);
  DdfFilteredRegressor ddf(plant, bp, 5.0, 50.0, T);
  VectorX qd_(n), qdd_(n), qd_p(n), tau = VectorX::Zero(n), a(n);
  Residuals r;
  const int steps = 3000;
  for (int k = 0; k <= steps; ++k) {
    af.update(sim.q(), sim.qd(), tau);
    ddf.update(sim.q(), sim.qd(), tau);
    if (k > 200) {  // after the DDF transient (0.2 s = 10 / λ_d)
      r.af = std::max(r.af, (af.phiF() * W - af.tauF()).lpNorm<Eigen::Infinity>());
      r.ddf = std::max(r.ddf, (ddf.phiF() * W - ddf.tauF()).lpNorm<Eigen::Infinity>());
    }
    // Reference acceleration by central differences of the smooth trajectory (only drives the plant).
    const double t = k * T, h = 1e-5;
    smoothState(plant, t + h, qd_p, qdd_);
    smoothState(plant, t - h, qd_p, a);
    qdd_ = (qdd_ - a) / (2 * h);
    smoothState(plant, t, qd_p, qd_);
    a = qdd_ + 20.0 * (qd_ - sim.qd()) + 100.0 * (qd_p - sim.q());
    tau = inverseDynamics(plant, data, sim.q(), sim.qd(), a);
    sim.step(tau);
  }
  return r;
}

TEST(FilteredRegressor, SimulatedPandaViscousOffset) {
  Model m = Model::panda();
  m.friction.coulomb.setZero();
  const Residuals r = simulatedResiduals(m, 5);
  std::printf("simulated Panda, viscous + offset: acceleration-free %.3e N m, DDF %.3e N m\n", r.af, r.ddf);
  EXPECT_LE(r.af, 1e-4);
  EXPECT_GE(r.ddf, 50.0 * r.af);
}

TEST(FilteredRegressor, SimulatedPandaSmoothCoulomb) {
  Model m = Model::panda();
  m.friction.smoothing = VectorX::Constant(m.dof(), 0.01);
  const Residuals r = simulatedResiduals(m, 20);
  std::printf("simulated Panda, smooth Coulomb: acceleration-free %.3e N m, DDF %.3e N m\n", r.af, r.ddf);
  EXPECT_LE(r.af, 2e-3);
  EXPECT_GE(r.ddf, 50.0 * r.af);
}

// One pass per control step (issue #12): a filter whose input the caller computed in its own pass —
// momentumInput() (acceleration-free: Φ1, Φ2, Φ_G, Φ_fric of (q, q̇)) or transformsInput() (DDF: the joint
// transforms of q) — prepares with prepareGiven() the same sample, bit for bit, as prepare() from (q, q̇); both
// orders, irregular steps. And the given buffer is the one used: transforms of another q change Φ_f.
TEST(FilteredRegressor, GivenInputsArePrepareBitForBit) {
  const Model m = Model::panda();
  const BaseParameters bp = computeBaseParameters(m);
  const int n = m.dof();
  RegressorData rd(m);
  int compared = 0;
  for (bool ddf : {false, true})
    for (int order : {1, 2}) {
      auto make = [&]() -> std::unique_ptr<FilteredRegressorBase> {
        std::unique_ptr<FilteredRegressorBase> f;
        if (ddf) f = std::make_unique<DdfFilteredRegressor>(m, bp, 5.0, 100.0, 1e-3);
        else f = std::make_unique<AccelerationFreeFilteredRegressor>(m, bp, 5.0, 1e-3);
        if (order == 2) f = std::make_unique<SecondOrderFilteredRegressor>(std::move(f), m, bp, 5.0, 1e-3);
        return f;
      };
      auto own = make(), given = make(), wrong = make();
      ASSERT_EQ(given->momentumInput() != nullptr, !ddf);
      ASSERT_EQ(given->transformsInput() != nullptr, ddf);
      VectorX q(n), qd(n), tau = VectorX::Zero(n);
      double t = 0.0;
      bool differs = false;
      for (int k = 0; k < 400; ++k) {
        const double step = 1e-3 * (1.0 + 0.3 * std::sin(0.37 * k));  // irregular, as in a log
        t += step;
        smoothState(m, t, q, qd);
        own->prepare(q, qd, tau, step);
        for (auto* f : {given.get(), wrong.get()}) {
          const VectorX qf = f == given.get() ? q : VectorX(q.array() + 1e-3);
          if (ddf) computeJointTransforms(m, qf, *f->transformsInput());
          else baseMomentumRegressors(m, rd, bp, qf, qd, *f->momentumInput());
          f->prepareGiven(q, qd, tau, step);
        }
        ASSERT_TRUE(own->candidatePhiF() == given->candidatePhiF()) << ddf << " " << order << " " << k;
        ASSERT_TRUE(own->candidateTauF() == given->candidateTauF()) << ddf << " " << order << " " << k;
        differs |= own->candidatePhiF() != wrong->candidatePhiF();
        own->commit();
        given->commit();
        wrong->commit();
        for (int j = 0; j < n; ++j) tau[j] = std::sin(0.01 * k + j);
        ++compared;
      }
      EXPECT_TRUE(differs) << "ddf " << ddf << " order " << order;
    }
  EXPECT_EQ(compared, 1600);
}

}  // namespace
}  // namespace rclrc
