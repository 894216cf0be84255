// Steady-state profile driver for the control step (README Speed): BM_ControlStep re-warms a fresh
// controller whenever its 40 s record runs out, so most of a perf profile of it is warm-up replays. This
// driver records one long closed-loop run, replays its first 31 s (the 30 s window full), and only then
// enables perf through its control FIFO, for the remaining steps, then disables it:
//   mkfifo /tmp/rclrc_ctl
//   perf record -e cpu-clock -D -1 --control fifo:/tmp/rclrc_ctl -o step.perf
//     build/bench/rclrc_step_profile --perf-ctl /tmp/rclrc_ctl [--kind rclrc] [--seconds 120]
// (one command line)
//   perf report -i step.perf --no-children --sort symbol
// Without --perf-ctl it only reports the steady steps' mean time.
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "control_record.hpp"

namespace {

void perfControl(std::FILE* ctl, const char* cmd) {
  if (!ctl) return;
  std::fputs(cmd, ctl);
  std::fflush(ctl);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rclrc;
  std::string kind_name = "rclrc", ctl_path;
  double seconds = 120.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 < argc && a == "--kind") kind_name = argv[++i];
    else if (i + 1 < argc && a == "--seconds") seconds = std::stod(argv[++i]);
    else if (i + 1 < argc && a == "--perf-ctl") ctl_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: %s [--kind rclrc|clrc|slotine_li] [--seconds S > 31] [--perf-ctl FIFO]\n", argv[0]);
      return 2;
    }
  }
  constexpr int kWarm = 31000;
  const int steps = static_cast<int>(seconds / bench::kDt);
  if (steps <= kWarm + 1000) {
    std::fprintf(stderr, "--seconds must exceed 32\n");
    return 2;
  }
  const ControllerKind kind = controllerKindFromString(kind_name);
  std::fprintf(stderr, "recording %.0f s of closed loop (%s)...\n", seconds, kind_name.c_str());
  const bench::Record& r = bench::record(kind, steps);
  const Model& m = bench::smoothPanda();
  AdaptiveController ctrl(m, bench::benchConfig(kind));
  Command cmd(m.dof());
  auto stepAt = [&](int k) {
    return ctrl.step(Measurement{r.q[k], r.qd[k]}, Reference{r.q_d[k], r.qd_d[k], r.qdd_d[k]}, cmd);
  };
  for (int k = 0; k < kWarm; ++k) stepAt(k);
  std::FILE* ctl = ctl_path.empty() ? nullptr : std::fopen(ctl_path.c_str(), "w");
  if (!ctl_path.empty() && !ctl) {
    std::fprintf(stderr, "%s: cannot open the perf control FIFO: %s\n", ctl_path.c_str(), std::strerror(errno));
    return 1;
  }
  const std::int64_t sel0 = ctrl.memory().selectionVersion();
  perfControl(ctl, "enable\n");
  const auto t0 = std::chrono::steady_clock::now();
  int bad = 0;
  for (int k = kWarm; k < steps; ++k) bad += stepAt(k) != Status::Ok;
  const auto t1 = std::chrono::steady_clock::now();
  perfControl(ctl, "disable\n");
  if (ctl) std::fclose(ctl);
  const double us = std::chrono::duration<double, std::micro>(t1 - t0).count() / (steps - kWarm);
  std::printf("%s: %d steady steps (window full), mean %.3f us per step, %d not Ok, %lld new selections in them\n",
              kind_name.c_str(), steps - kWarm, us, bad,
              static_cast<long long>(ctrl.memory().selectionVersion() - sel0));
  return bad == 0 ? 0 : 1;
}
