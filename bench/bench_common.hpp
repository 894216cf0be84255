#pragma once
// Shared set-up for all rclrc benchmarks: named robots, a fixed pseudo-random set of states cycled through
// (so caches and branch predictors see varied inputs, as in a control loop), and per-call tail sampling.
#include <benchmark/benchmark.h>

#include <chrono>
#include <string_view>
#include <vector>

#include "rclrc/model/model.hpp"

namespace rclrc::bench {

/// Number of states cycled through (a power of two: the index wraps with a mask).
constexpr int kNumStates = 64;

/// Joint-space states of one robot (kNumStates each): q inside the position limits, q̇, q̈ uniform in
/// ±2 rad/s, ±5 rad/s², tau = inverse dynamics of (q, q̇, q̈) with friction, and a reference velocity
/// q̇_r = q̇ + uniform ±0.5 rad/s (the ζ ≠ q̇ of a tracking control law; q̈ serves as its ζ̇ = q̈_r).
struct States {
  std::vector<VectorX> q, qd, qdd, tau, qd_r;
};

/// The model benchmarked under a name ("panda", or "chainN" = tests' randomChain(N, seed N)); built once,
/// aborts on an unknown name.
const Model& benchModel(std::string_view robot);
/// The fixed state set of that robot (seeded, identical in every run).
const States& benchStates(std::string_view robot);

/// Max |a - b| / (1 + |b|): the agreement with rclrc checked before timing (peers and regressors).
inline double scaledError(const VectorX& a, const VectorX& b) {
  return ((a - b).array().abs() / (1.0 + b.array().abs())).maxCoeff();
}
constexpr double kAgreeTol = 1e-9;

/// Median cost of a steady_clock::now() pair, subtracted from sampled call durations.
double clockOverheadNs();
/// Sets counters p50_ns, p90_ns, p99_ns (per call) from the sampled durations; sorts `samples`.
void setTailCounters(benchmark::State& state, std::vector<double>& samples);

/// Runs call(k) once per benchmark iteration with k cycling through 0..kNumStates-1. Every sample_period-th
/// call is timed on its own (default: a prime period, so the sampled calls visit every state); the per-call
/// quantiles become counters. With the default the sampling costs about one clock read per 30 calls, so it
/// barely moves the mean; calls of several µs (the control step) are sampled every call (period 1) so that
/// the p99 rests on enough samples.
template <class Call>
void runCycled(benchmark::State& state, Call&& call, int sample_period = 61) {
  const int kSamplePeriod = sample_period;
  using Clock = std::chrono::steady_clock;
  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(state.max_iterations / kSamplePeriod + 1));
  int k = 0, until_sample = kSamplePeriod;
  for (auto _ : state) {
    if (--until_sample == 0) {
      until_sample = kSamplePeriod;
      const auto t0 = Clock::now();
      call(k);
      const auto t1 = Clock::now();
      samples.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    } else {
      call(k);
    }
    k = (k + 1) & (kNumStates - 1);
  }
  setTailCounters(state, samples);
}

}  // namespace rclrc::bench
