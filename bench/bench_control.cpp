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
#include "control_record.hpp"
#include "rclrc/control/controller.hpp"

namespace rclrc::bench {
namespace {

constexpr int kRecordSteps = 40000, kWarmSteps = 31000;

void BM_ControlStep(benchmark::State& state, ControllerKind kind, int warm_steps) {
  const Record& r = record(kind, kRecordSteps);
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
