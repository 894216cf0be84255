// Steady-state profile driver for the control step (docs/speed.md): BM_ControlStep re-warms a fresh
// controller whenever its 40 s record runs out, so most of a perf profile of it is warm-up replays. This
// driver records one long closed-loop run, replays its first 31 s (the 30 s window full), and only then
// enables perf through its control FIFO, for the remaining steps, then disables it:
//   mkfifo /tmp/rclrc_ctl
//   perf record -e cpu-clock -D -1 --control fifo:/tmp/rclrc_ctl -o step.perf
//     build/bench/rclrc_step_profile --perf-ctl /tmp/rclrc_ctl [--kind rclrc] [--seconds 120]
// (one command line)
//   perf report -i step.perf --no-children --sort symbol
// Without --perf-ctl it only reports the steady steps' mean time. --tails times every step after the warm-up
// alone and sorts the steps by what the memory and the controller did in them (Class below: a selection, a
// check's periods by their place and with a block close in them, a close alone, the controller's staged
// factor of a newer Θ_e, its L⁻¹, none of these), with each class's quantiles and its share of the steps above
// the overall p99: where the p99 comes from (docs/speed.md). --warm S0 replays S0 s before the timed steps
// instead of 31 (2: the window filling, as BM_ControlStep's _filling variants).
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "control_record.hpp"

namespace {

void perfControl(std::FILE* ctl, const char* cmd) {
  if (!ctl) return;
  std::fputs(cmd, ctl);
  std::fflush(ctl);
}

// What the memory and the controller did in one step, by priority; a step counts in the first class that
// applies. A block closes at the start of the push after the one that completed it (pushes ≡ 1 mod
// block_steps, from the second block on); a check starts at a push that is a multiple of check_every and, when
// the Rayleigh test does not reject it at once, is spread over the following pushes (its Cholesky stages, then
// its inverse iterations), the last of which makes the selection when it succeeds; the controller then stages
// the new Θ_e's factor over the next periods and adopts it, then forms its L⁻¹ a stage a period in the periods
// with neither a newer factor nor a check. Before the first excited Θ_e (IE) the law uses none.
enum Class {
  kSelection,
  kCheckClose,
  kCheckFirst,
  kCheckLater,
  kCheckAtOnce,
  kBlockClose,
  kNoThetaE,
  kFactorFirst,
  kFactorStage,
  kAdoption,
  kInverseStage,
  kPlain,
  kClasses
};
const char* const kClassName[kClasses] = {
    "new selection",         "check + block close", "check, 1st period",   "check, later period",
    "check ended at once",   "block close",         "no Theta_e in use yet", "newer factor, 1st",
    "newer factor, later",   "adoption",            "L^-1 stage",          "none of these"};

double quantile(const std::vector<double>& sorted, double p) {
  return sorted[static_cast<std::size_t>(p * static_cast<double>(sorted.size() - 1))];
}

int tailReport(rclrc::AdaptiveController& ctrl, const rclrc::bench::Record& r, int warm, int steps,
               const std::string& kind) {
  using namespace rclrc;
  using Clock = std::chrono::steady_clock;
  Command cmd(static_cast<int>(r.q[0].size()));
  const ExcitationMemory& mem = ctrl.memory();
  const int block = mem.options().block_steps;
  std::vector<double> t;
  std::vector<int> cls;
  t.reserve(static_cast<std::size_t>(steps - warm));
  cls.reserve(t.capacity());
  int bad = 0;
  bool selected_before = false;  // the step before made a selection
  for (int k = warm; k < steps; ++k) {
    const std::int64_t version = mem.selectionVersion(), checks = mem.checks(), adopted = ctrl.adoptedSelection();
    const bool evaluating = mem.evaluating(), by_inverse = ctrl.solvesByInverse();
    const auto t0 = Clock::now();
    bad += ctrl.step(Measurement{r.q[k], r.qd[k]}, Reference{r.q_d[k], r.qd_d[k], r.qdd_d[k]}, cmd) != Status::Ok;
    const auto t1 = Clock::now();
    t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    const bool selected = mem.selectionVersion() != version;
    const bool check = evaluating || mem.evaluating() || mem.checks() != checks;
    const bool close = mem.pushes() > block && (mem.pushes() - 1) % block == 0;
    const bool adopting = ctrl.adoptedSelection() != adopted;
    const auto classify = [&]() {
      if (selected) return kSelection;
      if (check && close) return kCheckClose;
      if (check) return evaluating ? kCheckLater : mem.evaluating() ? kCheckFirst : kCheckAtOnce;
      if (close) return kBlockClose;
      if (adopted < 0) return kNoThetaE;
      if (adopting) return kAdoption;
      if (adopted < version) return selected_before ? kFactorFirst : kFactorStage;  // a newer Θ_e being factored
      return by_inverse ? kPlain : kInverseStage;
    };
    cls.push_back(classify());
    selected_before = selected;
  }
  std::vector<double> all = t;
  std::sort(all.begin(), all.end());
  const double p99 = quantile(all, 0.99);
  std::printf("%s: %zu steps after a %.0f s warm-up, timed one by one (steady_clock around each), p50 %.2f "
              "p90 %.2f p99 %.2f max %.2f us, %d not Ok\n",
              kind.c_str(), all.size(), warm * rclrc::bench::kDt, quantile(all, 0.5), quantile(all, 0.9), p99,
              all.back(), bad);
  std::printf("%-24s %8s %8s %8s %8s %9s %14s\n", "steps with", "count", "p50 us", "p90 us", "p99 us", "max us",
              "above all p99");
  for (int c = 0; c < kClasses; ++c) {
    std::vector<double> v;
    int above = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (cls[i] == c) {
        v.push_back(t[i]);
        above += t[i] > p99;
      }
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    std::printf("%-24s %8zu %8.2f %8.2f %8.2f %9.2f %14d\n", kClassName[c], v.size(), quantile(v, 0.5),
                quantile(v, 0.9), quantile(v, 0.99), v.back(), above);
  }
  return bad == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rclrc;
  std::string kind_name = "rclrc", ctl_path;
  double seconds = 120.0;
  bool tails = false;
  double warm_seconds = 31.0;  // the 30 s window full; 2: as BM_ControlStep's _filling variants
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 < argc && a == "--kind") kind_name = argv[++i];
    else if (i + 1 < argc && a == "--seconds") seconds = std::stod(argv[++i]);
    else if (i + 1 < argc && a == "--perf-ctl") ctl_path = argv[++i];
    else if (a == "--tails") tails = true;
    else if (i + 1 < argc && a == "--warm") warm_seconds = std::stod(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: %s [--kind rclrc|clrc|slotine_li] [--seconds S] [--warm S0 (31)] [--perf-ctl FIFO] "
                   "[--tails]\n",
                   argv[0]);
      return 2;
    }
  }
  const int warm = static_cast<int>(warm_seconds / bench::kDt);
  const int steps = static_cast<int>(seconds / bench::kDt);
  if (!(warm_seconds >= 0.0) || steps <= warm + 1000) {
    std::fprintf(stderr, "--seconds must exceed --warm + 1\n");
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
  for (int k = 0; k < warm; ++k) stepAt(k);
  std::FILE* ctl = ctl_path.empty() ? nullptr : std::fopen(ctl_path.c_str(), "w");
  if (!ctl_path.empty() && !ctl) {
    std::fprintf(stderr, "%s: cannot open the perf control FIFO: %s\n", ctl_path.c_str(), std::strerror(errno));
    return 1;
  }
  const std::int64_t sel0 = ctrl.memory().selectionVersion();
  if (tails) return tailReport(ctrl, r, warm, steps, kind_name);
  perfControl(ctl, "enable\n");
  const auto t0 = std::chrono::steady_clock::now();
  int bad = 0;
  for (int k = warm; k < steps; ++k) bad += stepAt(k) != Status::Ok;
  const auto t1 = std::chrono::steady_clock::now();
  perfControl(ctl, "disable\n");
  if (ctl) std::fclose(ctl);
  const double us = std::chrono::duration<double, std::micro>(t1 - t0).count() / (steps - warm);
  std::printf("%s: %d steps after a %.0f s warm-up, mean %.3f us per step, %d not Ok, %lld new selections in them\n",
              kind_name.c_str(), steps - warm, warm_seconds, us, bad,
              static_cast<long long>(ctrl.memory().selectionVersion() - sel0));
  return bad == 0 ? 0 : 1;
}
