// Cost of one adaptive-controller step on a realistic state sequence: a 40 s closed-loop simulated Panda run
// (smooth Coulomb plant = controller structure) is recorded once per kind; the benchmark replays it into a
// fresh controller, which (being deterministic) reproduces the recorded run exactly. The first 31 s are
// replayed before timing, so the 30 s excitation window is full and slides while timed; after the end of the
// record the replay wraps to 31 s.
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "rclrc/control/controller.hpp"
#include "rclrc/simulation/simulator.hpp"

namespace rclrc::bench {
namespace {

constexpr double kDt = 1e-3;
constexpr int kRecordSteps = 40000, kWarmSteps = 31000;

struct Record {
  std::vector<VectorX> q, qd, q_d, qd_d, qdd_d;
};

const Model& smoothPanda() {
  static const Model m = [] {
    Model p = Model::panda();
    p.friction.smoothing = VectorX::Constant(p.dof(), 0.01);
    p.finalize();
    return p;
  }();
  return m;
}

void reference(const Model& model, double t, VectorX& q, VectorX& qd, VectorX& qdd) {
  for (int j = 0; j < model.dof(); ++j) {
    const double w1 = 0.9 + 0.31 * j, w2 = 2.3 + 0.17 * j, a1 = 0.5, a2 = 0.2;
    const double p1 = w1 * t + 0.4 * j, p2 = w2 * t + 1.1 * j;
    q[j] = model.home[j] + a1 * std::sin(p1) + a2 * std::sin(p2);
    qd[j] = a1 * w1 * std::cos(p1) + a2 * w2 * std::cos(p2);
    qdd[j] = -a1 * w1 * w1 * std::sin(p1) - a2 * w2 * w2 * std::sin(p2);
  }
}

ControllerConfig benchConfig(ControllerKind kind) {
  const Model& m = smoothPanda();
  const int N = computeBaseParameters(m).m + 3 * m.dof();
  return ControllerConfig::paperDefaults(m, N, kind);
}

const Record& record(ControllerKind kind) {
  static std::map<ControllerKind, Record> cache;
  auto it = cache.find(kind);
  if (it != cache.end()) return it->second;
  const Model& m = smoothPanda();
  const int n = m.dof();
  AdaptiveController ctrl(m, benchConfig(kind));
  Simulator sim(m, SimulatorOptions{kDt, 5, 0.0, 0.0, 1});
  VectorX q_d(n), qd_d(n), qdd_d(n);
  reference(m, 0.0, q_d, qd_d, qdd_d);
  sim.reset(q_d, qd_d);
  Command cmd(n);
  Record r;
  for (int k = 0; k < kRecordSteps; ++k) {
    reference(m, k * kDt, q_d, qd_d, qdd_d);
    r.q.push_back(sim.q());
    r.qd.push_back(sim.qd());
    r.q_d.push_back(q_d);
    r.qd_d.push_back(qd_d);
    r.qdd_d.push_back(qdd_d);
    ctrl.step(Measurement{sim.q(), sim.qd()}, Reference{q_d, qd_d, qdd_d}, cmd);
    sim.step(cmd.tau);
  }
  return cache.emplace(kind, std::move(r)).first->second;
}

void BM_ControlStep(benchmark::State& state, ControllerKind kind, int warm_steps) {
  const Record& r = record(kind);
  const Model& m = smoothPanda();
  std::optional<AdaptiveController> ctrl;
  Command cmd(m.dof());
  auto stepAt = [&](int k) {
    ctrl->step(Measurement{r.q[k], r.qd[k]}, Reference{r.q_d[k], r.qd_d[k], r.qdd_d[k]}, cmd);
  };
  // A fresh controller replays the record up to warm_steps (kWarmSteps: the 30 s window is full; 2 s: the
  // timed steps also cover the window filling, when new Θ_e are selected at most checks); when the record
  // runs out it starts over (timing paused), so every timed step sees a continuous state sequence.
  auto warm = [&] {
    ctrl.emplace(m, benchConfig(kind));
    for (int k = 0; k < warm_steps; ++k) stepAt(k);
  };
  warm();
  int k = warm_steps;
  // Memory counters over the timed steps only (the warm-up replays are excluded).
  struct Counts {
    std::int64_t version, certified, checks, fallbacks, skipped;
  };
  auto counts = [&] {
    const ExcitationMemory& mem = ctrl->memory();
    return Counts{mem.selectionVersion(), mem.certified(), mem.checks(), mem.tracker().fallbacks(),
                  mem.checksSkipped()};
  };
  Counts c0 = counts(), sum{0, 0, 0, 0, 0};
  auto accumulate = [&] {
    const Counts c = counts();
    sum.version += c.version - c0.version;
    sum.certified += c.certified - c0.certified;
    sum.checks += c.checks - c0.checks;
    sum.fallbacks += c.fallbacks - c0.fallbacks;
    sum.skipped += c.skipped - c0.skipped;
  };
  runCycled(
      state,
      [&](int) {
        if (k == kRecordSteps) {
          state.PauseTiming();
          accumulate();
          warm();
          c0 = counts();
          k = warm_steps;
          state.ResumeTiming();
        }
        stepAt(k++);
        benchmark::DoNotOptimize(cmd.tau.data());
      },
      1);
  accumulate();
  state.counters["window_steps"] = ctrl->memory().windowSteps();
  // Per 1000 timed steps: λ_min checks, checks that passed the Cholesky certificate, new Θ_e (each one
  // refactors), checks skipped while a spread check was running; eigensolver fallbacks in all timed steps.
  const double per_k = 1000.0 / static_cast<double>(state.iterations());
  state.counters["checks_per_kstep"] = per_k * static_cast<double>(sum.checks);
  state.counters["certified_per_kstep"] = per_k * static_cast<double>(sum.certified);
  state.counters["selections_per_kstep"] = per_k * static_cast<double>(sum.version);
  state.counters["skipped_per_kstep"] = per_k * static_cast<double>(sum.skipped);
  state.counters["fallbacks"] = static_cast<double>(sum.fallbacks);
}

// The host's share of the tails: a fixed chain of arithmetic of about one control step (no memory traffic, no
// branches that depend on data), timed per call like the control steps. Its p50 is the work; whatever its p99
// adds is the machine's (interrupts, a virtual CPU descheduled), and bounds what a p99 can show here.
void BM_ConstantWork(benchmark::State& state) {
  const int chain = static_cast<int>(state.range(0));
  double x = 1.0;
  runCycled(
      state,
      [&](int) {
        for (int i = 0; i < chain; ++i) {
          x = x * 1.0000001 + 1e-9;
          benchmark::DoNotOptimize(x);
        }
      },
      1);
}

}  // namespace

BENCHMARK(BM_ConstantWork)->Arg(1800)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ControlStep, rclrc, ControllerKind::Rclrc, kWarmSteps)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ControlStep, clrc, ControllerKind::Clrc, kWarmSteps)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ControlStep, slotine_li, ControllerKind::SlotineLi, kWarmSteps)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ControlStep, rclrc_filling, ControllerKind::Rclrc, 2000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ControlStep, clrc_filling, ControllerKind::Clrc, 2000)->Unit(benchmark::kMicrosecond);

}  // namespace rclrc::bench
