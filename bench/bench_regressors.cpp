// Regressors: Slotine–Li Φ (control-law case ζ = q̇_r ≠ q̇), the momentum family Φ1, Φ2, Φ_G, the base form
// [Φ P_m, Φ_fric] a composite adaptive law consumes, and the scaling of Φ with n on random chains.
// Each benchmark checks once, before timing, that its regressor reproduces the dynamics (else it reports an
// error), then times one call per iteration cycling through benchStates(robot).
#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/regressors/regressors.hpp"

namespace {

using namespace rclrc;
using namespace rclrc::bench;

void BM_Regressor(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  RegressorData rd(model);
  Data data(model);
  const VectorX W = model.linkParameters();
  const VectorX tau = rnea(model, data, s.q[0], s.qd[0], s.qd_r[0], s.qdd[0]);
  if (scaledError(regressor(model, rd, s.q[0], s.qd[0], s.qd_r[0], s.qdd[0]) * W, tau) > kAgreeTol) {
    state.SkipWithError("Phi W disagrees with rclrc::rnea");
    return;
  }
  runCycled(state, [&](int k) {
    benchmark::DoNotOptimize(regressor(model, rd, s.q[k], s.qd[k], s.qd_r[k], s.qdd[k]).data());
    benchmark::ClobberMemory();
  });
}

void BM_MomentumRegressors(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  RegressorData rd(model);
  Data data(model);
  const VectorX W = model.linkParameters();
  momentumRegressors(model, rd, s.q[0], s.qd[0]);
  const VectorX Mqd = crba(model, data, s.q[0]) * s.qd[0];
  const VectorX CTqd = coriolisMatrix(model, data, s.q[0], s.qd[0]).transpose() * s.qd[0];
  const VectorX G = gravityTorque(model, data, s.q[0]);
  if (scaledError(rd.Y1 * W, Mqd) > kAgreeTol || scaledError(rd.Y2 * W, CTqd) > kAgreeTol ||
      scaledError(rd.YG * W, G) > kAgreeTol) {
    state.SkipWithError("Phi1/Phi2/Phi_G disagree with M qd / C^T qd / G");
    return;
  }
  runCycled(state, [&](int k) {
    momentumRegressors(model, rd, s.q[k], s.qd[k]);
    benchmark::DoNotOptimize(rd.Y1.data());
    benchmark::DoNotOptimize(rd.Y2.data());
    benchmark::DoNotOptimize(rd.YG.data());
    benchmark::ClobberMemory();
  });
}

// What the base-form benchmarks share: the workspaces, the output [Φ P_m, Φ_fric], and the check that it
// reproduces the dynamics at the first state: Yb [P_p W; f] = rnea + friction.
struct BaseSetup {
  explicit BaseSetup(const char* robot)
      : model(benchModel(robot)),
        s(benchStates(robot)),
        bp(computeBaseParameters(model)),
        rd(model),
        data(model),
        n(model.dof()),
        Yb(n, bp.m + 3 * n),
        Wb(bp.project(model.linkParameters())) {}
  bool reproducesTorque() {
    VectorX theta(bp.m + 3 * n);
    theta << Wb, model.frictionParameters();
    const VectorX tau =
        rnea(model, data, s.q[0], s.qd[0], s.qd_r[0], s.qdd[0]) + frictionTorque(model, data, s.qd[0]);
    return scaledError(Yb * theta, tau) <= kAgreeTol;
  }
  const Model& model;
  const States& s;
  const BaseParameters bp;
  RegressorData rd;
  Data data;
  const int n;
  MatrixX Yb;
  const VectorX Wb;  // P_p W
};

/// The n × (m + 3n) regressor [Φ P_m, Φ_fric] of the base-parameter and friction vector [P_p W; f].
void BM_BaseRegressor(benchmark::State& state, const char* robot) {
  BaseSetup b(robot);
  const States& s = b.s;
  auto build = [&](int k) { controlRegressor(b.model, b.rd, b.bp, s.q[k], s.qd[k], s.qd_r[k], s.qdd[k], b.Yb); };
  build(0);
  if (!b.reproducesTorque()) {
    state.SkipWithError("[Phi P_m, Phi_fric] [P_p W; f] disagrees with rnea + friction");
    return;
  }
  runCycled(state, [&](int k) {
    build(k);
    benchmark::DoNotOptimize(b.Yb.data());
    benchmark::ClobberMemory();
  });
}

/// What the control step computes (RCLRC, issue #12): the filter's Φ1, Φ2, Φ_G with the control
/// law's products Y Ŵ and Yᵀe_s in one pass (controlProductsAndMomentumRegressors, `products_and_momentum`); the
/// same with the whole base [Φ P_m, Φ_fric] formed (controlAndMomentumRegressors, `control_and_momentum`: what the
/// step did before, and what forming Y costs); the momentum family alone in base form (baseMomentumRegressors).
enum class StepPart { Momentum, ControlRows, Products };
void BM_StepRegressors(benchmark::State& state, const char* robot, StepPart part) {
  BaseSetup b(robot);
  const States& s = b.s;
  BaseMomentumRegressors mom(b.n, b.bp.m);
  VectorX W(b.Yb.cols()), tau(b.n), g(b.Yb.cols());
  W << b.Wb, b.model.frictionParameters();
  auto build = [&](int k) {
    if (part == StepPart::ControlRows)
      controlAndMomentumRegressors(b.model, b.rd, b.bp, s.q[k], s.qd[k], s.qd_r[k], s.qdd[k], b.Yb, mom);
    else if (part == StepPart::Products)
      controlProductsAndMomentumRegressors(b.model, b.rd, b.bp, s.q[k], s.qd[k], s.qd_r[k], s.qdd[k], W,
                                           s.qd_r[k], tau, g, mom);
    else
      baseMomentumRegressors(b.model, b.rd, b.bp, s.q[k], s.qd[k], mom);
  };
  tau.setZero();
  build(0);
  const VectorX Mqd = crba(b.model, b.data, s.q[0]) * s.qd[0];
  const VectorX G = gravityTorque(b.model, b.data, s.q[0]);
  bool agree = scaledError(mom.P1 * b.Wb, Mqd) <= kAgreeTol && scaledError(mom.PG * b.Wb, G) <= kAgreeTol;
  if (part == StepPart::ControlRows) agree = agree && b.reproducesTorque();
  if (part == StepPart::Products) {  // against the formed regressor's products
    controlRegressor(b.model, b.rd, b.bp, s.q[0], s.qd[0], s.qd_r[0], s.qdd[0], b.Yb);
    agree = agree && scaledError(tau, b.Yb * W) <= kAgreeTol &&
            scaledError(g, b.Yb.transpose() * s.qd_r[0]) <= kAgreeTol;
  }
  if (!agree) {
    state.SkipWithError("the step's regressors disagree with M qd, G, rnea + friction or the formed Y");
    return;
  }
  runCycled(state, [&](int k) {
    tau.setZero();
    build(k);
    benchmark::DoNotOptimize(b.Yb.data());
    benchmark::DoNotOptimize(tau.data());
    benchmark::DoNotOptimize(g.data());
    benchmark::DoNotOptimize(mom.P1.data());
    benchmark::ClobberMemory();
  });
}

}  // namespace

BENCHMARK_CAPTURE(BM_Regressor, panda, "panda");
BENCHMARK_CAPTURE(BM_MomentumRegressors, panda, "panda");
BENCHMARK_CAPTURE(BM_BaseRegressor, panda, "panda");
BENCHMARK_CAPTURE(BM_StepRegressors, products_and_momentum_panda, "panda", StepPart::Products);
BENCHMARK_CAPTURE(BM_StepRegressors, control_and_momentum_panda, "panda", StepPart::ControlRows);
BENCHMARK_CAPTURE(BM_StepRegressors, momentum_panda, "panda", StepPart::Momentum);
// The step's pass with and without Y formed against n: O(n) products beside the O(n²) momentum rows, against the
// O(n²) Slotine–Li rows and their two mat-vecs' worth (bench/summarize.py fits the exponents).
BENCHMARK_CAPTURE(BM_StepRegressors, products_and_momentum/chain7, "chain7", StepPart::Products);
BENCHMARK_CAPTURE(BM_StepRegressors, products_and_momentum/chain14, "chain14", StepPart::Products);
BENCHMARK_CAPTURE(BM_StepRegressors, products_and_momentum/chain28, "chain28", StepPart::Products);
BENCHMARK_CAPTURE(BM_StepRegressors, products_and_momentum/chain56, "chain56", StepPart::Products);
BENCHMARK_CAPTURE(BM_StepRegressors, control_and_momentum/chain7, "chain7", StepPart::ControlRows);
BENCHMARK_CAPTURE(BM_StepRegressors, control_and_momentum/chain14, "chain14", StepPart::ControlRows);
BENCHMARK_CAPTURE(BM_StepRegressors, control_and_momentum/chain28, "chain28", StepPart::ControlRows);
BENCHMARK_CAPTURE(BM_StepRegressors, control_and_momentum/chain56, "chain56", StepPart::ControlRows);
// Scaling with n (bench/summarize.py fits the exponent of the median time vs n over these).
BENCHMARK_CAPTURE(BM_Regressor, chain7, "chain7");
BENCHMARK_CAPTURE(BM_Regressor, chain14, "chain14");
BENCHMARK_CAPTURE(BM_Regressor, chain28, "chain28");
BENCHMARK_CAPTURE(BM_Regressor, chain56, "chain56");
