// Learning-layer benchmarks: excitation memory push (with the λ_min check) and the three ways of checking
// λ_min, for the paper's size n = 7, N = 64, τ_d = 30 s, T = 1 ms (NOTES §6).
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "rclrc/learning/excitation_memory.hpp"
#include "rclrc/learning/filters.hpp"

namespace {

using rclrc::ExcitationMemory;
using rclrc::MatrixX;
using rclrc::MinEigenTracker;
using rclrc::VectorX;

constexpr int kRows = 7;
constexpr int kParams = 64;
constexpr int kSamples = 256;  // distinct Φ_f cycled through

/// Φ_f samples with graded column scales (cond(Θ) ≈ 1e5, like a mildly exciting trajectory) and τ_f.
struct Samples {
  std::vector<MatrixX> Phi;
  std::vector<VectorX> tau;
  Samples() {
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int k = 0; k < kSamples; ++k) {
      MatrixX P(kRows, kParams);
      for (int j = 0; j < kParams; ++j)
        for (int i = 0; i < kRows; ++i) P(i, j) = 10.0 * std::exp(-6.0 * j / kParams) * U(rng);
      Phi.push_back(P);
      VectorX t(kRows);
      for (int i = 0; i < kRows; ++i) t[i] = U(rng);
      tau.push_back(t);
    }
  }
};

const Samples& samples() {
  static const Samples s;
  return s;
}

ExcitationMemory::Options paperOptions() {
  ExcitationMemory::Options o;  // T = 1 ms, τ_d = 30 s, B = 100, check every push
  o.check_every = 1;
  return o;
}

/// A memory whose window is full (31 s of pushes), built once.
const ExcitationMemory& filledMemory() {
  static const ExcitationMemory mem = [] {
    ExcitationMemory m(kRows, kParams, paperOptions());
    const Samples& s = samples();
    std::mt19937 rng(7);
    for (int k = 0; k < 31000; ++k) {
      const int i = static_cast<int>(rng() % kSamples);
      m.push(s.Phi[i], s.tau[i]);
    }
    return m;
  }();
  return mem;
}

double lambdaMinOf(const MatrixX& A) {
  return Eigen::SelfAdjointEigenSolver<MatrixX>(A, Eigen::EigenvaluesOnly).eigenvalues()[0];
}

// One push per iteration with the λ_min check every push (window full; each call is timed for the tails:
// block boundaries, LLT passes and selections are the rare slow pushes).
void BM_ExcitationPush(benchmark::State& state) {
  ExcitationMemory mem = filledMemory();
  const Samples& s = samples();
  std::vector<double> ns;
  ns.reserve(1 << 20);
  const std::int64_t checks0 = mem.checks(), cert0 = mem.certified(), ver0 = mem.selectionVersion(),
                     qr0 = mem.quickRejections();
  int k = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(mem.push(s.Phi[k], s.tau[k]));
    const auto t1 = std::chrono::steady_clock::now();
    if (ns.size() < ns.capacity()) ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    k = (k + 37) % kSamples;
  }
  std::sort(ns.begin(), ns.end());
  if (!ns.empty()) {
    const auto q = [&](double p) {
      return ns[static_cast<std::size_t>(p * static_cast<double>(ns.size() - 1))];
    };
    state.counters["p50_ns"] = q(0.5);
    state.counters["p99_ns"] = q(0.99);
    state.counters["p999_ns"] = q(0.999);
    state.counters["max_ns"] = ns.back();
  }
  const double checks = static_cast<double>(mem.checks() - checks0);
  state.counters["llt_pass_frac"] = checks > 0 ? static_cast<double>(mem.certified() - cert0) / checks : 0.0;
  state.counters["selections"] = static_cast<double>(mem.selectionVersion() - ver0);
  state.counters["quick_reject_frac"] =
      checks > 0 ? static_cast<double>(mem.quickRejections() - qr0) / checks : 0.0;
  state.counters["memory_MB"] = static_cast<double>(mem.memoryBytes()) / 1048576.0;
}
BENCHMARK(BM_ExcitationPush)->Arg(kParams)->Unit(benchmark::kMicrosecond);

// Push without the check (accept = false): the window bookkeeping alone.
void BM_ExcitationPushNoCheck(benchmark::State& state) {
  ExcitationMemory mem = filledMemory();
  const Samples& s = samples();
  int k = 0;
  for (auto _ : state) {
    mem.push(s.Phi[k], s.tau[k], false);
    benchmark::ClobberMemory();
    k = (k + 37) % kSamples;
  }
}
BENCHMARK(BM_ExcitationPushNoCheck)->Arg(kParams)->Unit(benchmark::kMicrosecond);

// The Rayleigh-quotient rejection (one symmetric mat-vec) with the eigenvector of the stored Θ_e.
void BM_ExcitationCheck_rayleigh(benchmark::State& state) {
  const ExcitationMemory& mem = filledMemory();
  MinEigenTracker tr(kParams);
  tr.setWarmStart(mem.tracker().eigenvector());
  for (auto _ : state) benchmark::DoNotOptimize(tr.rejectByRayleigh(mem.theta(), mem.sigmaE()));
  state.counters["rejects"] = tr.rejectByRayleigh(mem.theta(), mem.sigmaE()) ? 1.0 : 0.0;
}
BENCHMARK(BM_ExcitationCheck_rayleigh)
    ->Name("BM_ExcitationCheck/rayleigh_reject")
    ->Unit(benchmark::kMicrosecond);

// Cholesky of Θ - s I in one piece, at s = factor · λ_min: 0.999 succeeds (the full factorization), 1.001
// fails (s = σ_e above λ_min(Θ_k), the common case once the window is full).
void BM_ExcitationCheck_certify(benchmark::State& state, double factor) {
  const MatrixX& theta = filledMemory().theta();
  const double shift = factor * lambdaMinOf(theta);
  MinEigenTracker tr(kParams);
  for (auto _ : state) benchmark::DoNotOptimize(tr.certifyAbove(theta, shift));
  state.counters["passes"] = tr.certifyAbove(theta, shift) ? 1.0 : 0.0;
}
BENCHMARK_CAPTURE(BM_ExcitationCheck_certify, llt, 0.999)
    ->Name("BM_ExcitationCheck/llt")
    ->Unit(benchmark::kMicrosecond);

// The same factorization by Eigen's LLT (the peer of the staged, left-looking one above, same run).
void BM_ExcitationCheck_llt_eigen(benchmark::State& state) {
  const MatrixX& theta = filledMemory().theta();
  const double shift = 0.999 * lambdaMinOf(theta);
  Eigen::LLT<MatrixX> llt(kParams);
  MatrixX A(kParams, kParams);
  for (auto _ : state) {
    A = theta;
    A.diagonal().array() -= shift;
    llt.compute(A);
    benchmark::DoNotOptimize(llt.info());
  }
  state.counters["passes"] = llt.info() == Eigen::Success ? 1.0 : 0.0;
}
BENCHMARK(BM_ExcitationCheck_llt_eigen)->Name("BM_ExcitationCheck/llt_eigen")->Unit(benchmark::kMicrosecond);

// One stage of the Cholesky spread over 4 control periods (the controller's default spread_steps): stage
// Arg of 0..3, timed alone (manual time), after the earlier stages. With 8 stages (llt_panel), one 8-column
// panel each: the timings StagedCholesky's cost model is fitted to.
void BM_ExcitationCheck_llt_stage(benchmark::State& state, int stages) {
  const MatrixX& theta = filledMemory().theta();
  const double shift = 0.999 * lambdaMinOf(theta);
  const int stage = static_cast<int>(state.range(0));
  rclrc::StagedCholesky chol(kParams, stages);
  for (auto _ : state) {
    chol.start(theta, shift);
    for (int s = 0; s < stage; ++s) chol.advance();
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(chol.advance());
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
  const int begin = stage == 0 ? 0 : chol.stageEnds()[static_cast<std::size_t>(stage - 1)];
  state.counters["columns"] = chol.stageEnds()[static_cast<std::size_t>(stage)] - begin;
}
// start(): the copy of the lower triangle and the shift, which runs in the first stage's period.
void BM_ExcitationCheck_llt_start(benchmark::State& state) {
  const MatrixX& theta = filledMemory().theta();
  const double shift = 0.999 * lambdaMinOf(theta);
  rclrc::StagedCholesky chol(kParams, 4);
  for (auto _ : state) {
    chol.start(theta, shift);
    benchmark::DoNotOptimize(chol.matrixL().data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ExcitationCheck_llt_start)->Name("BM_ExcitationCheck/llt_start")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ExcitationCheck_llt_stage, of_4, 4)
    ->Name("BM_ExcitationCheck/llt_stage_of_4")
    ->DenseRange(0, 3)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ExcitationCheck_llt_stage, panel, 8)
    ->Name("BM_ExcitationCheck/llt_panel")
    ->DenseRange(0, 7)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_CAPTURE(BM_ExcitationCheck_certify, llt_fail, 1.001)
    ->Name("BM_ExcitationCheck/llt_fail")
    ->Unit(benchmark::kMicrosecond);

// Inverse iteration with the factor of Θ_k - s I, s = 0.999 λ_min(Θ_k), warm-started from the λ_min
// eigenvector of the window 1 s earlier (the realistic warm start).
void BM_ExcitationCheck_inverse_iteration(benchmark::State& state) {
  ExcitationMemory mem = filledMemory();
  const Samples& s = samples();
  MinEigenTracker tr(kParams);
  const MatrixX theta_old = mem.theta();
  tr.certifyAbove(theta_old, 0.5 * lambdaMinOf(theta_old));
  tr.refine(theta_old, 0.5 * lambdaMinOf(theta_old));
  const VectorX x_old = tr.eigenvector();
  for (int k = 0; k < 1000; ++k) mem.push(s.Phi[(k * 37) % kSamples], s.tau[(k * 37) % kSamples], false);
  const MatrixX& theta = mem.theta();
  const double shift = 0.999 * lambdaMinOf(theta);
  tr.certifyAbove(theta, shift);
  const std::int64_t fallbacks0 = tr.fallbacks();  // the cold-start set-up above may fall back
  double lambda = 0.0;
  for (auto _ : state) {
    tr.setWarmStart(x_old);
    benchmark::DoNotOptimize(lambda = tr.refine(theta, shift));
  }
  state.counters["iterations"] = tr.lastIterations();
  state.counters["fallbacks"] = static_cast<double>(tr.fallbacks() - fallbacks0);
  state.counters["rel_err"] = std::abs(lambda - lambdaMinOf(theta)) / lambdaMinOf(theta);
}
BENCHMARK(BM_ExcitationCheck_inverse_iteration)
    ->Name("BM_ExcitationCheck/inverse_iteration")
    ->Unit(benchmark::kMicrosecond);

// Full eigenvalue solve (eigenvalues only), for the record.
void BM_ExcitationCheck_eigensolver(benchmark::State& state) {
  const MatrixX& theta = filledMemory().theta();
  MinEigenTracker tr(kParams);
  for (auto _ : state) benchmark::DoNotOptimize(tr.eigensolverMin(theta));
  const Eigen::SelfAdjointEigenSolver<MatrixX> es(theta, Eigen::EigenvaluesOnly);
  state.counters["cond"] = es.eigenvalues().maxCoeff() / es.eigenvalues()[0];
}
BENCHMARK(BM_ExcitationCheck_eigensolver)
    ->Name("BM_ExcitationCheck/eigensolver")
    ->Unit(benchmark::kMicrosecond);

// Low-pass filter on a 7 × 64 filtered-regressor-sized matrix.
void BM_LowPassFilter7x64(benchmark::State& state) {
  const rclrc::LowPassFilter f(5.0, 1e-3);
  MatrixX X = MatrixX::Random(kRows, kParams);
  const MatrixX U = MatrixX::Random(kRows, kParams);
  for (auto _ : state) {
    f.update(X, U);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LowPassFilter7x64);

}  // namespace
