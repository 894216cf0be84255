// Excitation memory (paper eqs. (7), (9); NOTES §6): window bookkeeping, no drift against recomputation,
// exact λ_min selection, ξ, memory bound, determinism and no allocation in push.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "alloc_guard.hpp"
#include "rclrc/learning/excitation_memory.hpp"
#include "test_helpers.hpp"

using namespace rclrc;
using Opt = ExcitationMemory::Options;

namespace {

double lambdaMin(const MatrixX& A) {
  Eigen::SelfAdjointEigenSolver<MatrixX> es(A, Eigen::EigenvaluesOnly);
  return es.eigenvalues()[0];
}

double maxRel(const MatrixX& A, const MatrixX& B) {
  return (A - B).cwiseAbs().maxCoeff() / B.cwiseAbs().maxCoeff();
}

/// Test-side ring of the last `cap` samples and a from-scratch (long double) window sum.
struct SampleRing {
  int n, N, cap;
  std::vector<MatrixX> Phi;
  std::vector<VectorX> tau;
  long count = 0;
  SampleRing(int n_, int N_, int cap_) : n(n_), N(N_), cap(cap_), Phi(cap_), tau(cap_) {}
  void add(const MatrixX& P, const VectorX& t) {
    Phi[count % cap] = P;
    tau[count % cap] = t;
    ++count;
  }
  /// Scalar = long double for a reference more accurate than the memory, double for speed.
  template <class Scalar = long double>
  void window(int L, double dt, MatrixX& Theta, VectorX& Nv) const {
    using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
    using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
    Mat Th = Mat::Zero(N, N);
    Vec nv = Vec::Zero(N);
    for (long k = count - L; k < count; ++k) {
      const Mat P = Phi[k % cap].cast<Scalar>();
      Th.noalias() += P.transpose() * P;
      nv.noalias() += P.transpose() * tau[k % cap].cast<Scalar>();
    }
    Theta = (static_cast<Scalar>(dt) * Th).template cast<double>();
    Nv = (static_cast<Scalar>(dt) * nv).template cast<double>();
  }
};

/// A Φ_f-like sample whose excitation swells and fades with period `period` pushes: entries uniform in ±1,
/// column j scaled by colscale[j] (a spread spectrum), all scaled by 1 + 0.9 sin(2πk/period).
MatrixX swellingSample(std::mt19937& rng, long k, double period, const VectorX& colscale, int n) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double s = 1.0 + 0.9 * std::sin(2.0 * M_PI * static_cast<double>(k) / period);
  MatrixX P(n, colscale.size());
  for (int i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < colscale.size(); ++j) P(i, j) = s * colscale[j] * U(rng);
  return P;
}

}  // namespace

TEST(ExcitationMemory, OptionsAreValidatedWithMessages) {
  Opt o;
  EXPECT_EQ(ExcitationMemory(7, 64, o).blocks(), 300);
  o.block_steps = 0;
  try {
    ExcitationMemory m(2, 3, o);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("block_steps"), std::string::npos) << e.what();
  }
  o = Opt{};
  o.window = 0.05;  // shorter than one block of 100 ms
  EXPECT_THROW(ExcitationMemory(2, 3, o), std::invalid_argument);
  o = Opt{};
  o.check_every = 0;
  EXPECT_THROW(ExcitationMemory(2, 3, o), std::invalid_argument);
  o = Opt{};
  o.sigma = -1.0;
  EXPECT_THROW(ExcitationMemory(2, 3, o), std::invalid_argument);
  for (const auto& [field, set] :
       {std::pair<const char*, void (*)(Opt&)>{"stages", [](Opt& x) { x.stages = 0; }},
        {"iterations_per_push", [](Opt& x) { x.iterations_per_push = -1; }}}) {
    o = Opt{};
    set(o);
    try {
      ExcitationMemory m(2, 3, o);
      ADD_FAILURE() << field << ": no throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ExcitationMemory(0, 3, Opt{}), std::invalid_argument);
}

TEST(ExcitationMemory, WindowLengthAndContentsMatchDefinition) {
  // T = 1, τ_d = 10, B = 3: K = 3, window = current block (1..3) + 2 complete blocks, L ∈ [7, 9] once full.
  Opt o;
  o.dt = 1.0;
  o.window = 10.0;
  o.block_steps = 3;
  ExcitationMemory mem(2, 3, o);
  EXPECT_EQ(mem.blocks(), 3);
  std::mt19937 rng(1);
  SampleRing ring(2, 3, 16);
  const std::vector<int> expected{1, 2, 3, 4, 5, 6, 7, 8, 9, 7, 8, 9, 7, 8, 9, 7};
  for (int k = 0; k < 16; ++k) {
    const MatrixX P = MatrixX::Random(2, 3);
    const VectorX t = VectorX::Random(2);
    mem.push(P, t, false);
    ring.add(P, t);
    EXPECT_EQ(mem.windowSteps(), expected[k]) << k;
    MatrixX Th;
    VectorX Nv;
    ring.window(mem.windowSteps(), o.dt, Th, Nv);
    EXPECT_LE(maxRel(mem.theta(), Th), 1e-14) << k;
    EXPECT_LE((mem.n() - Nv).cwiseAbs().maxCoeff() / Nv.cwiseAbs().maxCoeff(), 1e-14) << k;
  }
  EXPECT_EQ(mem.selectionVersion(), 0);  // accept = false throughout
  EXPECT_EQ(mem.thetaE().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(mem.checks(), 0);
}

// 10⁶ pushes whose scale swings over 10^±3 (Φ_fᵀΦ_f over 10^±6): huge blocks leave the window while small
// ones remain, which plain add/remove would turn into a relative error of ~1e-4.
TEST(ExcitationMemory, NoDriftAfterMillionPushesSmallN) {
  const int n = 2, N = 4;
  Opt o;
  o.dt = 1e-3;
  o.window = 0.5;
  o.block_steps = 10;  // K = 50, window ≤ 500 samples
  ExcitationMemory mem(n, N, o);
  ASSERT_EQ(mem.blocks(), 50);
  SampleRing ring(n, N, 500);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  MatrixX P(n, N);
  VectorX t(n);
  double worst_theta = 0.0, worst_n = 0.0;
  for (long k = 1; k <= 1000000; ++k) {
    const double scale = std::pow(10.0, 3.0 * std::sin(2.0 * M_PI * static_cast<double>(k) / 7919.0));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < N; ++j) P(i, j) = scale * U(rng);
      t[i] = scale * U(rng);
    }
    mem.push(P, t, true);
    ring.add(P, t);
    if (k % 50000 == 0 || k == 1000000 || k == 1979 * 2 + 500) {
      MatrixX Th;
      VectorX Nv;
      ring.window(mem.windowSteps(), o.dt, Th, Nv);
      worst_theta = std::max(worst_theta, maxRel(mem.theta(), Th));
      worst_n = std::max(worst_n, (mem.n() - Nv).cwiseAbs().maxCoeff() / Nv.cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(worst_theta, 1e-12);
  EXPECT_LE(worst_n, 1e-12);
  RecordProperty("worst_theta_rel", std::to_string(worst_theta));
  std::printf("small N: worst relative error Theta %.2e, N %.2e\n", worst_theta, worst_n);
}

TEST(ExcitationMemory, NoDriftN64) {
  const int n = 7, N = 64;
  Opt o;
  o.dt = 1e-3;
  o.window = 1.0;
  o.block_steps = 50;  // K = 20, window ≤ 1000 samples
  o.check_every = 100;
  ExcitationMemory mem(n, N, o);
  SampleRing ring(n, N, 1000);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  MatrixX P(n, N);
  VectorX t(n);
  double worst_theta = 0.0, worst_n = 0.0;
  for (long k = 1; k <= 100000; ++k) {
    const double scale = std::pow(10.0, 2.0 * std::sin(2.0 * M_PI * static_cast<double>(k) / 15013.0));
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < n; ++i) P(i, j) = scale * U(rng);
    for (int i = 0; i < n; ++i) t[i] = scale * U(rng);
    mem.push(P, t, true);
    ring.add(P, t);
    if (k % 50000 == 0) {
      MatrixX Th;
      VectorX Nv;
      ring.window<double>(mem.windowSteps(), o.dt, Th, Nv);  // rounding ~1e-15 here, far below the bound
      worst_theta = std::max(worst_theta, maxRel(mem.theta(), Th));
      worst_n = std::max(worst_n, (mem.n() - Nv).cwiseAbs().maxCoeff() / Nv.cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(worst_theta, 1e-12);
  EXPECT_LE(worst_n, 1e-12);
  std::printf("N = 64: worst relative error Theta %.2e, N %.2e\n", worst_theta, worst_n);
}

TEST(MinEigenTracker, CertifiesAndRefinesKnownSpectrum) {
  const int N = 30;
  std::mt19937 rng(4);
  const Eigen::HouseholderQR<MatrixX> qr(MatrixX::Random(N, N));
  const MatrixX Q = qr.householderQ();
  VectorX d = VectorX::LinSpaced(N, 0.0, 6.0).array().exp() * 1e-2;  // 1e-2 .. 4, cond 400
  d[1] = d[0] * 1.5;
  const MatrixX A = Q * d.asDiagonal() * Q.transpose();
  MinEigenTracker tr(N);
  EXPECT_FALSE(tr.certifyAbove(A, d[0] * 1.000001));
  EXPECT_FALSE(tr.certifyAbove(A, 1.0));
  // Cold start at shift 0 (ratio λ_1/λ_2 = 2/3): may need the fallback; the value is right either way. The
  // later calls are warm-started from its eigenvector, as in the data selection.
  for (const double frac : {0.0, 0.5, 0.99, 0.999999}) {
    ASSERT_TRUE(tr.certifyAbove(A, frac * d[0])) << frac;
    const double l = tr.refine(A, frac * d[0]);
    EXPECT_NEAR(l, d[0], 1e-10 * d[0]) << frac;
    if (frac == 0.0) continue;
    EXPECT_FALSE(tr.lastFellBack()) << frac;
    EXPECT_NEAR(std::abs(tr.eigenvector().dot(Q.col(0))), 1.0, 1e-8) << frac;
    if (frac > 0.9) {
      EXPECT_LE(tr.lastIterations(), 4) << frac;  // shift just below λ_min: fast
    }
  }
  EXPECT_NEAR(tr.eigensolverMin(A), d[0], 1e-12);
  // The Rayleigh bound with the converged eigenvector rejects shifts above λ_min, never below.
  EXPECT_TRUE(tr.rejectByRayleigh(A, d[0] * (1.0 + 1e-9)));
  EXPECT_FALSE(tr.rejectByRayleigh(A, d[0] * (1.0 - 1e-9)));
  // A cluster at the bottom with a 1-iteration cap: the result is still right, through the fallback.
  d[1] = d[0] * (1.0 + 1e-9);
  const MatrixX B = Q * d.asDiagonal() * Q.transpose();
  MinEigenTracker capped(N, 1, 1e-14);
  ASSERT_TRUE(capped.certifyAbove(B, 0.0));
  EXPECT_NEAR(capped.refine(B, 0.0), d[0], 1e-12);
  EXPECT_TRUE(capped.lastFellBack());
  EXPECT_EQ(capped.fallbacks(), 1);
}

// Per checked, accepted step: brute-force λ_min(Θ_k). Θ_e must be Θ at the running argmax, σ_e its λ_min.
TEST(ExcitationMemory, SelectionIsArgmaxOfExactLambdaMin) {
  const int n = 3, N = 10;
  Opt o;
  o.dt = 1e-2;
  o.window = 1.0;
  o.block_steps = 5;  // K = 20, ~100 samples
  o.check_every = 3;
  ExcitationMemory mem(n, N, o);
  std::mt19937 rng(12);
  std::bernoulli_distribution accept_dist(0.7);
  VectorX colscale = VectorX::LinSpaced(N, 0.0, -2.0).array().exp();
  double best = 0.0;
  MatrixX best_theta = MatrixX::Zero(N, N);
  long selections = 0;
  double worst_sigma_rel = 0.0;
  for (long k = 1; k <= 6000; ++k) {
    const MatrixX P = swellingSample(rng, k, 1700.0, colscale, n);
    const VectorX t = VectorX::Random(n);
    const bool accept = accept_dist(rng);
    const std::int64_t v0 = mem.selectionVersion();
    const bool selected = mem.push(P, t, accept);
    EXPECT_EQ(mem.selectionVersion(), v0 + (selected ? 1 : 0));
    const bool checked = accept && k % o.check_every == 0;
    if (!checked) {
      EXPECT_FALSE(selected);
      continue;
    }
    const double lk = lambdaMin(mem.theta());
    if (selected) {
      ++selections;
      EXPECT_GT(lk, best * (1.0 - 1e-9)) << k;
      // The selection leaves Θ_e's lower triangle (what the law's Cholesky reads); thetaE() mirrors it.
      EXPECT_TRUE(MatrixX(mem.thetaELower().triangularView<Eigen::Lower>()) ==
                  MatrixX(mem.theta().triangularView<Eigen::Lower>())) << k;
      EXPECT_EQ((mem.thetaE() - mem.theta()).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_TRUE(mem.thetaE() == mem.thetaE().transpose()) << k;
      EXPECT_EQ((mem.nE() - mem.n()).cwiseAbs().maxCoeff(), 0.0);
      worst_sigma_rel = std::max(worst_sigma_rel, std::abs(mem.sigmaE() - lk) / lk);
      best = lk;
      best_theta = mem.theta();
    } else if (lk > best * (1.0 + 1e-8) && lk > 1e-12) {
      ADD_FAILURE() << "step " << k << ": lambda_min " << lk << " > best " << best << " not selected";
    }
  }
  EXPECT_GT(selections, 20);
  EXPECT_LE(worst_sigma_rel, 1e-8);
  EXPECT_EQ((mem.thetaE() - best_theta).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(mem.sigmaE(), lambdaMin(mem.thetaE()), 1e-8 * mem.sigmaE());
  EXPECT_GT(mem.certified(), 0);
  EXPECT_LT(mem.certified(), mem.checks());
  EXPECT_GT(mem.quickRejections(), 0);
  std::printf("selections %ld, checks %ld, LLT passes %ld, fallbacks %ld, worst sigma rel err %.1e\n",
              selections, static_cast<long>(mem.checks()), static_cast<long>(mem.certified()),
              static_cast<long>(mem.tracker().fallbacks()), worst_sigma_rel);
}

// The Rayleigh test's quotient is kept incrementally (xᵀ(S + E)x per block, + T‖Φ_f x‖² − T‖Z x‖² per push):
// wherever it is kept it equals xᵀΘ_k x computed from the assembled Θ_k, through block closes, selections
// (which move x) and a bias correction Z; every check it rejects is one whose certificate fails; and the
// selections are those of the exact λ_min (the test above).
TEST(ExcitationMemory, KeptRayleighQuotientEqualsDirect) {
  // With check_every > 1 the pushes between checks form xᵀ(S + E)x ahead of the next check (once x or S + E
  // moved): it must be the one of the current x and S + E, block closes and refined checks in between.
  for (const int every : {1, 5})
  for (const bool with_z : {false, true}) {
    const int n = 4, N = 16;
    Opt o;
    o.dt = 1e-2;
    o.window = 0.6;
    o.block_steps = 7;  // K = 8
    o.check_every = every;
    ExcitationMemory mem(n, N, o);
    std::mt19937 rng(31);
    const VectorX colscale = VectorX::LinSpaced(N, 0.0, -1.5).array().exp();
    long compared = 0, moved = 0;
    double worst = 0.0;
    std::uint64_t x_version = mem.tracker().vectorVersion();
    std::int64_t rejections = 0;
    for (long k = 1; k <= 3000; ++k) {
      const MatrixX P = swellingSample(rng, k, 900.0, colscale, n);
      const MatrixX Z = 0.1 * swellingSample(rng, k, 900.0, colscale, 2);
      const VectorX t = VectorX::Random(n);
      if (with_z)
        mem.push(P, t, true, &Z);
      else
        mem.push(P, t, true);
      if (mem.tracker().vectorVersion() != x_version) ++moved;
      x_version = mem.tracker().vectorVersion();
      if (mem.quickRejections() != rejections) {  // the test rejects only what the certificate would
        rejections = mem.quickRejections();
        MinEigenTracker tr(N);
        EXPECT_FALSE(tr.certifyAbove(mem.theta(), mem.bar())) << k;
      }
      const double kept = mem.keptRayleighQuotient();
      if (std::isnan(kept)) continue;
      const VectorX& x = mem.tracker().eigenvector();
      const double direct = x.dot(mem.theta() * x);
      worst = std::max(worst, std::abs(kept - direct) / mem.theta().diagonal().sum());
      ++compared;
    }
    EXPECT_GT(mem.selectionVersion(), 10) << with_z << " " << every;
    EXPECT_GT(moved, 10) << with_z << " " << every;
    EXPECT_GT(compared, 2500) << with_z << " " << every;  // kept after every check but those that refined
    EXPECT_LE(worst, 1e-14) << with_z << " " << every;
    EXPECT_GT(mem.quickRejections(), 1000 / every) << with_z << " " << every;
  }
}

// A weighted push (row_scale, the controller's ReversalWeights) is the push of the scaled copy D Φ_f, D τ_f:
// the same Θ_k and N_k bit for bit after every push, the same selections and (Θ_e, N_e); its kept Rayleigh
// quotient, (D Φ_f x) formed as D(Φ_f x), within rounding of the direct one. On every SIMD path (the fused
// rank update weights in its transpose; the others scale a copy inside the memory).
TEST(ExcitationMemory, RowScaledPushIsTheScaledCopysPush) {
  for (const int every : {1, 5}) {
    const int n = 4, N = 16;
    Opt o;
    o.dt = 1e-2;
    o.window = 0.6;
    o.block_steps = 7;
    o.check_every = every;
    ExcitationMemory mem(n, N, o), ref(n, N, o);
    std::mt19937 rng(77);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    const VectorX colscale = VectorX::LinSpaced(N, 0.0, -1.5).array().exp();
    double worst = 0.0;
    long compared = 0;
    for (long k = 1; k <= 3000; ++k) {
      const MatrixX P = swellingSample(rng, k, 900.0, colscale, n);
      const VectorX t = VectorX::Random(n);
      VectorX s(n);
      for (int r = 0; r < n; ++r) s[r] = (k + r) % 11 == 0 ? 0.0 : U(rng);
      const bool a = mem.push(P, t, true, nullptr, &s);
      const bool b = ref.push(MatrixX(s.asDiagonal() * P), VectorX(s.cwiseProduct(t)), true);
      ASSERT_EQ(a, b) << k;
      ASSERT_TRUE(mem.theta() == ref.theta()) << k;
      ASSERT_TRUE(mem.n() == ref.n()) << k;
      const double kept = mem.keptRayleighQuotient();
      if (std::isnan(kept)) continue;
      const VectorX& x = mem.tracker().eigenvector();
      worst = std::max(worst, std::abs(kept - x.dot(mem.theta() * x)) / mem.theta().diagonal().sum());
      ++compared;
    }
    EXPECT_GT(mem.selectionVersion(), 10) << every;
    EXPECT_EQ(mem.selectionVersion(), ref.selectionVersion()) << every;
    EXPECT_TRUE(mem.thetaE() == ref.thetaE()) << every;
    EXPECT_TRUE(mem.nE() == ref.nE()) << every;
    EXPECT_EQ(mem.quickRejections(), ref.quickRejections()) << every;
    EXPECT_GT(compared, 2000) << every;
    EXPECT_LE(worst, 1e-14) << every;
  }
}

// A check spread over pushes (stages, iterations_per_push) selects exactly what the same check does in one
// push: the same Θ_e, N_e, σ_e bit for bit, in the same order, adopted a few pushes later. With checks due
// while an evaluation runs, those are skipped and every selection is still exact.
TEST(ExcitationMemory, SpreadCheckSelectsTheSameAsOnePush) {
  const int n = 4, N = 24;
  Opt o;
  o.dt = 1e-2;
  o.window = 2.0;
  o.block_steps = 10;
  o.check_every = 25;  // > 3 stages + 20/2 refine pushes: no check is ever skipped
  Opt spread = o;
  spread.stages = 3;
  spread.iterations_per_push = 2;
  ExcitationMemory one(n, N, o), many(n, N, spread);
  ASSERT_EQ(many.tracker().stages(), 3);
  struct Sel {
    long push;
    double sigma;
    MatrixX theta;
    VectorX nv;
  };
  std::vector<Sel> a, b;
  std::mt19937 rng(21);
  const VectorX colscale = VectorX::LinSpaced(N, 0.0, -2.5).array().exp();
  long max_delay = 0;
  for (long k = 1; k <= 8000; ++k) {
    const MatrixX P = swellingSample(rng, k, 2300.0, colscale, n);
    const VectorX t = VectorX::Random(n);
    const bool accept = k % 7 != 0;
    if (one.push(P, t, accept)) a.push_back({k, one.sigmaE(), one.thetaE(), one.nE()});
    if (many.push(P, t, accept)) b.push_back({k, many.sigmaE(), many.thetaE(), many.nE()});
    EXPECT_EQ(many.windowSteps(), one.windowSteps());  // the window itself is the same
    if (!a.empty() && a.size() == b.size()) max_delay = std::max(max_delay, b.back().push - a.back().push);
  }
  ASSERT_GT(a.size(), 20u);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(many.checksSkipped(), 0);
  EXPECT_EQ(many.checks(), one.checks());
  EXPECT_EQ(many.certified(), one.certified());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].sigma, b[i].sigma) << i;
    EXPECT_EQ((a[i].theta - b[i].theta).cwiseAbs().maxCoeff(), 0.0) << i;
    EXPECT_EQ((a[i].nv - b[i].nv).cwiseAbs().maxCoeff(), 0.0) << i;
    EXPECT_GE(b[i].push - a[i].push, 3) << i;  // 3 stages, then at least one refine push
    EXPECT_LT(b[i].push - a[i].push, o.check_every) << i;
    EXPECT_EQ(b[i].theta, b[i].theta.transpose()) << i;  // both triangles
  }
  std::printf("%zu identical selections, adoption delay <= %ld pushes\n", a.size(), max_delay);

  // Checks every 2 pushes: most fall inside a running evaluation and are skipped; the selections that are
  // made still carry the exact λ_min of their Θ_e.
  spread.check_every = 2;
  ExcitationMemory busy(n, N, spread);
  std::mt19937 rng2(22);
  double worst = 0.0;
  long selections = 0;
  for (long k = 1; k <= 3000; ++k) {
    const MatrixX P = swellingSample(rng2, k, 1100.0, colscale, n);
    if (busy.push(P, VectorX::Random(n))) {
      ++selections;
      worst = std::max(worst, std::abs(busy.sigmaE() - lambdaMin(busy.thetaE())) / busy.sigmaE());
    }
  }
  EXPECT_GT(selections, 10);
  EXPECT_GT(busy.checksSkipped(), 0);
  EXPECT_LE(worst, 1e-8);
}

TEST(ExcitationMemory, SigmaExactN64AndXiAndLeastSquares) {
  const int n = 7, N = 64;
  Opt o;
  o.dt = 1e-3;
  o.window = 2.0;
  o.block_steps = 100;
  o.check_every = 10;
  o.sigma = 1e-3;
  ExcitationMemory mem(n, N, o);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const VectorX W = test::randomVector(N, rng, 2.0);
  const VectorX W_hat = test::randomVector(N, rng, 1.0);
  VectorX xi(N);
  double worst = 0.0;
  bool was_excited = false;
  for (long k = 1; k <= 4000; ++k) {
    MatrixX P(n, N);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < n; ++i) P(i, j) = std::exp(-4.0 * j / N) * U(rng);  // cond(Θ) ~ 1e4
    const VectorX t = P * W;  // exact linear parameterization: N = Θ W
    if (mem.push(P, t))
      worst = std::max(worst, std::abs(mem.sigmaE() - lambdaMin(mem.thetaE())) / mem.sigmaE());
    mem.xi(W_hat, xi);
    if (mem.excited()) {
      was_excited = true;
      EXPECT_GE(mem.sigmaE(), o.sigma);
      EXPECT_LE((xi - (mem.nE() - mem.thetaE() * W_hat)).cwiseAbs().maxCoeff(), 1e-12 * mem.nE().norm());
    } else {
      EXPECT_LE((xi - (mem.n() - mem.theta() * W_hat)).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + mem.n().norm()));
    }
  }
  ASSERT_TRUE(was_excited);
  EXPECT_LE(worst, 1e-8);
  mem.xi(W, xi);
  EXPECT_LE(xi.cwiseAbs().maxCoeff(), 1e-10 * mem.nE().cwiseAbs().maxCoeff());  // ξ = Θ_e (W - Ŵ)
  VectorX W_ls(N);
  mem.leastSquaresEstimate(W_ls);
  EXPECT_LE(test::relErr(W_ls, W), 1e-8);
  std::printf("N = 64: sigma_e %.4e, cond %.2e, worst sigma rel err %.1e, fallbacks %ld\n", mem.sigmaE(),
              Eigen::SelfAdjointEigenSolver<MatrixX>(mem.thetaE()).eigenvalues().maxCoeff() / mem.sigmaE(),
              worst, static_cast<long>(mem.tracker().fallbacks()));
}

TEST(ExcitationMemory, MemoryBoundPaperSize) {
  Opt o;  // T = 1 ms, τ_d = 30 s, B = 100
  const ExcitationMemory mem(7, 64, o);
  const std::size_t ring_bytes = 299u * (64u * 65u / 2u + 64u) * sizeof(double);
  EXPECT_GE(mem.memoryBytes(), ring_bytes);
  EXPECT_LE(mem.memoryBytes(), std::size_t{16} << 20);
  o.block_steps = 40;  // finer window, still within budget
  EXPECT_LE(ExcitationMemory(7, 64, o).memoryBytes(), std::size_t{16} << 20);
  std::printf("memory: B = 100: %.2f MB, B = 40: %.2f MB\n",
              static_cast<double>(mem.memoryBytes()) / 1048576.0,
              static_cast<double>(ExcitationMemory(7, 64, o).memoryBytes()) / 1048576.0);
}

TEST(ExcitationMemory, DeterministicSnapshotRestoreAndReset) {
  Opt o;
  o.dt = 1e-3;
  o.window = 0.3;
  o.block_steps = 20;
  ExcitationMemory a(3, 8, o), b(3, 8, o);
  std::mt19937 rng(3);
  std::vector<MatrixX> Ps;
  std::vector<VectorX> ts;
  for (int k = 0; k < 900; ++k) {
    Ps.push_back(MatrixX::Random(3, 8));
    ts.push_back(VectorX::Random(3));
  }
  for (int k = 0; k < 400; ++k) {
    a.push(Ps[k], ts[k]);
    b.push(Ps[k], ts[k]);
  }
  EXPECT_EQ((a.thetaE() - b.thetaE()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.sigmaE(), b.sigmaE());
  ExcitationMemory snap = a;
  for (int k = 400; k < 700; ++k) a.push(Ps[k], ts[k]);
  {
    test::AllocGuard guard;
    a = snap;  // restore: equal sizes, no allocation
    EXPECT_EQ(guard.count(), 0);
  }
  for (int k = 400; k < 900; ++k) {
    a.push(Ps[k], ts[k]);
    b.push(Ps[k], ts[k]);
  }
  EXPECT_EQ((a.theta() - b.theta()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.thetaE() - b.thetaE()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.selectionVersion(), b.selectionVersion());
  a.reset();
  ExcitationMemory fresh(3, 8, o);
  for (int k = 0; k < 300; ++k) {
    a.push(Ps[k], ts[k]);
    fresh.push(Ps[k], ts[k]);
  }
  EXPECT_EQ((a.thetaE() - fresh.thetaE()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.sigmaE(), fresh.sigmaE());
  EXPECT_EQ(a.windowSteps(), fresh.windowSteps());
}

TEST(ExcitationMemory, NoAllocPushXiAndChecks) {
  {  // the guard sees Eigen's malloc
    test::AllocGuard guard;
    VectorX v(100);
    v.setZero();
    EXPECT_GE(guard.count(), 1);
  }
  const int n = 7, N = 64;
  Opt o;
  o.dt = 1e-3;
  o.window = 0.5;
  o.block_steps = 25;
  ExcitationMemory mem(n, N, o);
  std::mt19937 rng(5);
  std::vector<MatrixX> Ps;
  std::vector<VectorX> ts;
  for (int k = 0; k < 64; ++k) {
    Ps.push_back(MatrixX::Random(n, N));
    ts.push_back(VectorX::Random(n));
  }
  Opt so = mem.options();
  so.stages = 4;
  so.iterations_per_push = 1;
  ExcitationMemory spread(n, N, so);
  for (int k = 0; k < 100; ++k) {
    mem.push(Ps[k % 64], ts[k % 64]);
    spread.push(Ps[k % 64], ts[k % 64]);
  }
  MinEigenTracker capped(N, 1, 1e-15);
  VectorX xi(N), W_hat = VectorX::Random(N);
  const MatrixX A = mem.theta() + MatrixX::Identity(N, N);
  const std::int64_t v0 = mem.selectionVersion(), c0 = mem.certified();
  const std::int64_t sv0 = spread.selectionVersion(), sc0 = spread.certified();
  long allocations = 0;
  {
    test::AllocGuard guard;
    for (int k = 0; k < 1500; ++k) {  // window fill: block boundaries, LLT passes and failures, selections
      mem.push(Ps[k % 64], ts[k % 64], k % 5 != 0);
      mem.xi(W_hat, xi);
      spread.push(Ps[k % 64], ts[k % 64], k % 5 != 0);  // checks spread over pushes
    }
    capped.certifyAbove(A, 0.0);
    capped.refine(A, 0.0);  // forced eigensolver fallback
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(mem.selectionVersion(), v0);
  EXPECT_GT(mem.certified(), c0);
  EXPECT_LT(mem.certified() - c0, mem.checks());
  EXPECT_EQ(capped.fallbacks(), 1);
  EXPECT_GT(spread.selectionVersion(), sv0);
  EXPECT_GT(spread.certified(), sc0);
}

TEST(ExcitationMemory, SelectionMarginKeepsOnlyClearImprovements) {
  // With a relative margin, each new Θ_e beats the previous σ_e by more than the margin; fewer selections.
  const int n = 3, N = 8;
  Opt o;
  o.dt = 1e-2;
  o.window = 2.0;
  o.block_steps = 5;
  o.check_every = 2;
  ExcitationMemory plain(n, N, o);
  o.selection_margin = 0.05;
  ExcitationMemory margin(n, N, o);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double prev = 0.0;
  long sel_plain = 0, sel_margin = 0;
  for (long k = 1; k <= 3000; ++k) {
    const double s = 1.0 + 0.5 * std::sin(static_cast<double>(k) / 300.0) + 1e-4 * static_cast<double>(k);
    MatrixX P(n, N);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < N; ++j) P(i, j) = s * U(rng);
    const VectorX t = VectorX::Random(n);
    sel_plain += plain.push(P, t) ? 1 : 0;
    if (margin.push(P, t)) {
      ++sel_margin;
      EXPECT_GT(margin.sigmaE(), 1.05 * prev);
      EXPECT_NEAR(margin.sigmaE(), lambdaMin(margin.thetaE()), 1e-8 * margin.sigmaE());
      prev = margin.sigmaE();
    }
  }
  EXPECT_GT(sel_margin, 0);
  EXPECT_LT(sel_margin, sel_plain);
  EXPECT_GE(plain.sigmaE(), margin.sigmaE());
  EXPECT_GE(margin.sigmaE() * 1.05, plain.sigmaE());  // within the margin of the argmax
  Opt bad;
  bad.selection_margin = -0.1;
  EXPECT_THROW(ExcitationMemory(n, N, bad), std::invalid_argument);
}
