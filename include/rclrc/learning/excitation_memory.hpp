#pragma once
// Excitation memory and data selection of RCLRC (paper eqs. (7), (9); NOTES §6, §10).
//
//   Θ_k = Σ_{window} T Φ_fᵀ Φ_f  (N×N),   N_k = Σ_{window} T Φ_fᵀ τ_f  (N),
//   σ_k = λ_min(Θ_k);  if σ_k > σ_e:  (Θ_e, N_e, σ_e) ← (Θ_k, N_k, σ_k),
//   ξ = N_e - Θ_e Ŵ once σ_e ≥ σ (interval excitation reached), else ξ = N_k - Θ_k Ŵ.
//
// The sliding window is kept as block sums, never as Φ_f samples (NOTES §6: a sample ring for τ_d = 30 s at
// 1 kHz, n = 7, N = 64 would take 109 MB). See ExcitationMemory for the exact window and the numerics.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <limits>

#include "rclrc/learning/staged_cholesky.hpp"
#include "rclrc/spatial/spatial.hpp"

namespace rclrc {

/// λ_min of a symmetric matrix A in the steps used by the data selection, each usable on its own:
///  0. rejectByRayleigh(A, s): true if xᵀA x ≤ s for the current unit eigenvector estimate x, which proves
///     λ_min(A) ≤ s (the Rayleigh quotient bounds λ_min from above). One mat-vec; since Θ_k drifts slowly
///     from Θ_e, whose weak direction x is, it rejects most "no new maximum" steps without factorizing.
///  1. certifyAbove(A, s): Cholesky of A - s I (StagedCholesky). It succeeds iff (to rounding) λ_min(A) > s,
///     and fails at the first non-positive pivot, so the common "no new maximum" case is cheap. In stages:
///     beginCertify(A, s), then certifyStep() once per stage (the tracker was built with `stages`).
///  2. refine(A, s) after a successful certification: shifted inverse iteration with the factor just
///     computed, warm-started from the previous eigenvector. Since every eigenvalue exceeds s, it converges
///     to λ_min, fast when s is just below λ_min (ratio (λ_1 - s)/(λ_2 - s)). The eigenvalue is read from the
///     shifted Rayleigh quotient s + xᵀy/yᵀy (y = (A - sI)⁻¹x), which keeps the small difference λ_1 - s
///     accurate. Stops when the residual ‖(A - sI)ŷ - δŷ‖ ≤ tolerance·(s + δ) (which bounds the error), or
///     when δ changes by less than 1e-2·tolerance·(s + δ) between iterations; at most max_iterations solves.
///     If it does not converge, it falls back to a full eigenvalue solve (bounded cost, counted in
///     fallbacks()). Fallbacks happen on cold starts far from λ_min with a clustered bottom of the spectrum
///     (e.g. the first check, shift 0); once s tracks σ_e, a few iterations suffice. In pieces:
///     beginRefine(), then refineStep(A, s, k, λ) runs at most k more iterations and returns true once λ is
///     known.
///  3. eigensolverMin(A): SelfAdjointEigenSolver, eigenvalues only (for the record and the fallback).
/// All steps read the lower triangle of A only. No method allocates after construction (sizes must equal N).
class MinEigenTracker {
 public:
  explicit MinEigenTracker(int N, int max_iterations = 20, double tolerance = 1e-10, int stages = 1);

  bool rejectByRayleigh(const MatrixX& A, double shift) noexcept;
  /// xᵀA x for the current unit estimate x (lower triangle of A): the quotient rejectByRayleigh compares.
  double quadraticForm(const MatrixX& A) noexcept;
  bool certifyAbove(const MatrixX& A, double shift) noexcept;
  double refine(const MatrixX& A, double shift) noexcept;
  double eigensolverMin(const MatrixX& A) noexcept;

  void beginCertify(const MatrixX& A, double shift) noexcept;
  /// One stage of the certificate: Factoring (more stages to go), Ready (λ_min > shift) or Failed.
  StagedCholesky::State certifyStep() noexcept { return chol_.advance(); }
  void beginRefine() noexcept;
  /// Up to `iterations` (≥ 1) more inverse iterations, then the fallback if max_iterations is reached.
  /// Returns true with lambda set once done. Requires a Ready certificate.
  bool refineStep(const MatrixX& A, double shift, int iterations, double& lambda) noexcept;

  /// Unit eigenvector estimate for λ_min from the last refine (the warm start of the next one).
  const VectorX& eigenvector() const noexcept { return x_; }
  /// Set the warm start of the next refine (unit-normalized here; size N, nonzero).
  void setWarmStart(const Eigen::Ref<const VectorX>& x) noexcept;
  /// Changes whenever the estimate x does (reset, setWarmStart, each inverse iteration, the fallback): a
  /// quotient xᵀA x kept by a caller is of the current x while this value is unchanged.
  std::uint64_t vectorVersion() const noexcept { return x_version_; }
  int lastIterations() const noexcept { return last_iterations_; }
  bool lastFellBack() const noexcept { return last_fell_back_; }
  std::int64_t fallbacks() const noexcept { return fallbacks_; }
  int stages() const noexcept { return chol_.stages(); }
  std::size_t memoryBytes() const noexcept;
  void reset() noexcept;

 private:
  int max_iterations_;
  double tolerance_;
  StagedCholesky chol_;
  Eigen::SelfAdjointEigenSolver<MatrixX> eig_;
  VectorX x_, y_;
  std::uint64_t x_version_ = 0;
  double delta_prev_ = 0.0;
  int last_iterations_ = 0;
  bool last_fell_back_ = false;
  std::int64_t fallbacks_ = 0;
};

/// Sliding-window excitation matrix Θ and vector N with max-λ_min data selection.
///
/// Window. Samples are grouped in blocks of B = block_steps pushes. K = ⌊τ_d/(B T)⌋ (≥ 1, computed with a
/// 1e-9 relative tolerance so that 30 s / (100 · 1 ms) gives 300). After a push the window holds the current
/// block, with p ∈ [1, B] samples including this push, plus the last K-1 complete blocks; its length is
/// L = (K-1)B + p samples, i.e. L T ∈ (K B T - B T, K B T] ⊆ (τ_d - 2BT, τ_d] (⊆ (τ_d - BT, τ_d] when τ_d is
/// a multiple of B T). Until K-1 blocks have completed, the window holds every sample pushed since reset().
/// windowSteps() returns L. B = 1 gives an exact sliding window of ⌊τ_d/T⌋ samples (and K-1 stored N×N
/// blocks).
///
/// Storage. K-1 ring slots hold each complete block's sum (lower triangle of Θ packed, plus N), i.e.
/// (K-1)(N(N+1)/2 + N) doubles: 5.1 MB for N = 64, τ_d = 30 s, T = 1 ms, B = 100. memoryBytes() is the total.
///
/// Numerics (no drift). The current block is accumulated from zero at each block start, so its rounding error
/// is bounded by B samples. The sum S of the complete blocks in the window changes only at block boundaries
/// (add the block just completed, subtract the block leaving), with Neumaier compensation (S, E): the error
/// of S + E stays at ε‖S‖ plus ε² times the sum of all block magnitudes ever added, so it does not drift. Θ_k
/// = (S + E) + C_current is assembled only when needed (a check, theta(); O(N²)). A push does O(n N²) work,
/// plus O(N²) at a block boundary, plus the check (O(n N) when the Rayleigh test rejects, else O(N³) in one
/// push or spread over stages); never O(K N²).
///
/// Selection. At pushes whose count (since reset) is a multiple of check_every and whose accept flag is true,
/// λ_min(Θ_k) > σ_e is ruled out cheaply by the Rayleigh test xᵀΘ_k x ≤ σ_e − δ when possible (after the first
/// selection; x the tracker's unit estimate, which changes only when a check is refined; δ = N²ε tr|Θ_k|, above the
/// rounding of the quotient and of the certificate, so that the test only rejects what the certificate would: the
/// selections are a function of the Θ_k alone), else certified by a Cholesky of Θ_k - σ_e I and only then computed by
/// inverse iteration; a new maximum (above (1 + selection_margin) σ_e) replaces (Θ_e, N_e, σ_e) and increments
/// selectionVersion(). So with margin 0 Θ_e is the argmax of λ_min over the checked, accepted steps, and with a margin
/// it is within that factor of it (σ_e = 0, Θ_e = 0, N_e = 0 before the first selection). With Options::expiry (off by
/// default) the bar ages and a restart test can clear the window (Expiry; docs/payload.md).
///
/// Spreading a check (bounded work per push). With stages = 1 and iterations_per_push = 0 (the defaults) a
/// check runs to completion inside its push. Otherwise the candidate (Θ_k, N_k) of the checking push is
/// snapshot there and its evaluation is spread: the checking push does the Rayleigh test, the snapshot and
/// the first Cholesky stage; the next stages - 1 pushes one stage each; then each push runs at most
/// iterations_per_push inverse iterations (starting in the push of the last stage only when stages = 1)
/// until λ_min is known, and the push that completes it adopts the snapshot if it beats the bar. The result
/// is the one the same check would give unspread (the same Θ_k, the same bar); only its adoption comes a few
/// pushes later. A check due while an evaluation is still running is skipped (checksSkipped()). Nothing
/// else about the window changes.
///
/// State. push changes: the current block (C, c, fill), at block boundaries S, E, the ring slot and its
/// cursor, Θ_k, N_k, the counters, the running check (snapshot, factor, iterate), and on selection Θ_e, N_e,
/// σ_e, the version and the tracker's warm start; with expiry on also the stored fit's factor and W_e, the
/// CUSUM, and on a restart the window (cleared), the bar's score and the settling count (Expiry::settle: the
/// pushes after a restart that change nothing but that count).
/// The object is copyable; copy-assignment between memories of equal sizes (a snapshot and its restore) does
/// not allocate and costs a memcpy of memoryBytes().
class ExcitationMemory {
 public:
  /// Expiry of the stored data (docs/payload.md). Both off (0) is the paper's rule: Θ_e = argmax λ_min over
  /// all time, kept forever.
  ///  - Aging: a new window wins when λ_min(Θ_k) > (1 + margin) σ_e e^{−rate (t − t_e)}, t_e the time of the
  ///    check that selected Θ_e; so a newer window of nearly the same excitation replaces old data.
  ///  - Restart test: δ_k = ‖N_k − Θ_k W_e‖ / (tr(Θ_k) ‖W_e‖), W_e = Θ_e⁻¹N_e the stored data's own fit. For
  ///    exact data δ_k is a lower bound on ‖W_k − W_e‖/‖W_e‖ for any W_k that explains the window
  ///    (‖Θ_k x‖ ≤ λ_max(Θ_k)‖x‖ ≤ tr(Θ_k)‖x‖); with one W for both it is at the data floor whatever Ŵ does,
  ///    so the test does not see the estimate's own convergence. Page's CUSUM g ← max(0, g + δ_k/θ − 1) at
  ///    every check push (accepted or not) fires at g ≥ 1: the window is cleared, the bar set to 0 (the
  ///    argmax restarts on the new data) and Θ_e, N_e stay in use until the new window's first selection.
  ///    The test is armed once the window no longer overlaps the samples of Θ_e (K·B pushes after the check
  ///    that selected it, so window and stored data are disjoint) and W_e of the current Θ_e is known (a
  ///    Cholesky of Θ_e spread over the `stages` pushes before the test arms).
  struct Expiry {
    double rate = 0.0;               ///< aging rate λ_x [1/s], finite, >= 0 (0: the score never ages)
    double restart_threshold = 0.0;  ///< CUSUM reference θ (relative parameter change), finite, >= 0 (0: off)
    /// After a restart the window takes no sample for this long [s], finite, >= 0: the filtered samples
    /// still carry the old plant through the filter's memory (≈ e^{−αt}(1 + αt) of the change for L² at
    /// α), and the test fires within a second of a change (docs/payload.md).
    double settle = 0.0;
  };
  /// The restart test skips a window whose tr(Θ_k) is below this share of tr(Θ_e): it holds almost none of
  /// the stored data's content (a hold whose rows near rest the reversal weights took out), and its δ is a
  /// ratio of two vanishing sums. A skipped check changes neither δ nor the CUSUM.
  static constexpr double kMinWindowShare = 1e-3;
  struct Options {
    double dt = 1e-3;       ///< sample period T (s)
    double window = 30.0;   ///< τ_d (s)
    int block_steps = 100;  ///< B: window granularity in pushes
    double sigma = 0.0;     ///< IE threshold σ ≥ 0: excited() once σ_e ≥ σ (and a selection exists)
    int check_every = 1;    ///< λ_min check decimation (1 = every push)
    double selection_margin = 0.0;  ///< a new Θ_k is kept only if λ_min(Θ_k) > (1 + margin) σ_e (0: eq. (9))
    int stages = 1;                 ///< pushes over which a check's Cholesky is spread (1: all in its push)
    int iterations_per_push = 0;  ///< inverse iterations per push during a check (0: until converged)
    int max_iterations = 20;      ///< inverse-iteration cap (then eigensolver fallback)
    double tolerance = 1e-10;     ///< inverse-iteration relative residual tolerance
    Expiry expiry;                ///< expiry of the stored data (off by default: the paper's rule)
  };

  /// n ≥ 1 rows of Φ_f, N ≥ 1 parameters. Throws std::invalid_argument naming the bad option.
  ExcitationMemory(int n, int N, const Options& options);

  /// Add one sample: Φ_f (n×N), τ_f (n). accept = false skips the data selection for this push (the
  /// controller passes false at low ‖q̇‖, NOTES §10); the window is updated regardless.
  /// Returns true iff Θ_e was replaced. Inputs are not checked (assert only): validate before calling.
  bool push(const Eigen::Ref<const MatrixX>& Phi_f, const Eigen::Ref<const VectorX>& tau_f,
            bool accept = true) noexcept {
    return push(Phi_f, tau_f, accept, nullptr);
  }
  /// The same with a bias correction (QdNoiseCompensation): the sample adds T (Φ_fᵀΦ_f − ZᵀZ) to Θ, Z having
  /// N columns and at most kernels::kMaxRows rows (nullptr: none, as above). Θ_k may then be indefinite; a
  /// selection still needs λ_min(Θ_k) > σ_e ≥ 0, certified by a Cholesky, so Θ_e is positive definite.
  /// row_scale (n, not with Z): the sample's rows weighted, as push(D Φ_f, D τ_f) with D = diag(row_scale)
  /// (ReversalWeights' D^½), without the caller's copy: Θ and N take the bits of that copy's push.
  bool push(const Eigen::Ref<const MatrixX>& Phi_f, const Eigen::Ref<const VectorX>& tau_f, bool accept,
            const MatrixX* Z, const VectorX* row_scale = nullptr) noexcept;

  /// out = ξ = N_e - Θ_e Ŵ if excited(), else N_k - Θ_k Ŵ (eq. (9)); out has size N.
  void xi(const Eigen::Ref<const VectorX>& W_hat, Eigen::Ref<VectorX> out) const noexcept;
  bool excited() const noexcept { return version_ > 0 && sigma_e_ >= opt_.sigma; }

  /// Replaces options().expiry (the controller passes its config's values before each push). Values must be
  /// finite and >= 0 (assert only). Switching the test off clears its CUSUM; the window is kept.
  void setExpiry(const Expiry& expiry) noexcept;
  /// Restart-test state: the last δ_k (NaN before the test first ran), its maximum since reset(), the CUSUM
  /// g and the number of restarts since reset().
  double residualStatistic() const noexcept { return delta_; }
  double maxResidualStatistic() const noexcept { return delta_max_; }
  double cusum() const noexcept { return cusum_; }
  /// Pushes still to be skipped after the last restart (Expiry::settle), 0 otherwise.
  std::int64_t settlingPushes() const noexcept { return settle_left_; }
  std::int64_t restarts() const noexcept { return restarts_; }
  /// The score a new window must beat now: (1 + margin) σ_e e^{−rate (t − t_e)} (0 right after a restart).
  double bar() const noexcept { return selectionBar(); }
  /// W_e = Θ_e⁻¹N_e of the restart test, valid when fitVersion() == selectionVersion() (-1: none yet).
  const VectorX& storedFit() const noexcept { return w_e_; }
  std::int64_t fitVersion() const noexcept { return fit_version_; }

  /// Θ_k (N×N, both triangles). Assembled from the block sums on first access after a push (a cache: the
  /// memory, like the controller that owns it, is used from one thread).
  const MatrixX& theta() const noexcept {
    assembleTheta();
    return theta_;
  }
  const VectorX& n() const noexcept { return nvec_; }          ///< N_k (N)
  /// Θ_e (N×N, both triangles; the upper one mirrored on the first access after a selection).
  const MatrixX& thetaE() const noexcept {
    mirrorThetaE();
    return theta_e_;
  }
  /// Θ_e's lower triangle, all a Cholesky reads (the strict upper triangle is valid only after thetaE()): a
  /// selection leaves the mirroring to the first reader that needs it, off the selecting step (issue #12).
  const MatrixX& thetaELower() const noexcept { return theta_e_; }
  const VectorX& nE() const noexcept { return n_e_; }          ///< N_e (N)
  double sigmaE() const noexcept { return sigma_e_; }          ///< σ_e = λ_min(Θ_e)
  std::int64_t selectionVersion() const noexcept { return version_; }

  /// (Θ_e + reg I)⁻¹ N_e, the least-squares fixed point of the stored data (NOTES §10 diagnostic).
  /// Not real-time: allocates (LDLT).
  void leastSquaresEstimate(Eigen::Ref<VectorX> out, double reg = 0.0) const;

  /// Back to the state after construction.
  void reset() noexcept;

  int rows() const noexcept { return n_; }
  int params() const noexcept { return N_; }
  const Options& options() const noexcept { return opt_; }
  int blocks() const noexcept { return K_; }  ///< K
  int windowSteps() const noexcept;           ///< L, samples in the current window
  std::int64_t pushes() const noexcept { return pushes_; }
  std::int64_t checks() const noexcept { return checks_; }                     ///< λ_min checks run
  std::int64_t certified() const noexcept { return certified_; }               ///< checks whose LLT succeeded
  std::int64_t quickRejections() const noexcept { return quick_rejections_; }  ///< checks rejected by step 0
  std::int64_t checksSkipped() const noexcept { return skipped_; }  ///< due while an evaluation was running
  bool evaluating() const noexcept { return eval_ != Eval::Idle; }  ///< a spread check is in progress
  const MinEigenTracker& tracker() const noexcept { return tracker_; }
  /// The Rayleigh test's xᵀΘ_k x as kept for the next check (x = tracker().eigenvector()), or NaN where a
  /// part of it will first be recomputed from its matrix (a diagnostic: reading it changes nothing).
  double keptRayleighQuotient() const noexcept {
    return q_x_ == tracker_.vectorVersion() && q_se_ok_ && q_c_ok_ ? q_se_ + q_c_
                                                                   : std::numeric_limits<double>::quiet_NaN();
  }
  std::size_t memoryBytes() const noexcept;

 private:
  enum class Eval { Idle, Factoring, Refining };
  bool evaluate() noexcept;
  // The bar a new Θ_k must beat: σ_e, raised by the optional relative margin (fewer, larger selections).
  // With aging, the score of Θ_e decays from σ_e since the check that selected it (NaN-free: pushes ≥ t_e).
  double selectionBar() const noexcept {
    double score = score_;
    if (opt_.expiry.rate > 0.0 && version_ > 0)
      score *= std::exp(-opt_.expiry.rate * opt_.dt * static_cast<double>(pushes_ - selected_at_));
    return score * (1.0 + opt_.selection_margin);
  }
  bool restartTest() noexcept;  // the CUSUM of δ_k at a check push; true when it fires
  void restart() noexcept;      // clear the window, bar to 0
  void clearWindow() noexcept;  // the window's sums, ring bookkeeping and current block (not the ring slots)
  void advanceFit() noexcept;   // W_e of the current Θ_e, one Cholesky stage per push
  void closeBlock() noexcept;
  // xᵀΘ_k x at the tracker's x, kept as q_se_ + q_c_: xᵀ(S + E)x once per block (S + E changes at block
  // closes), and the current block's xᵀC x = Σ T‖Φ_f x‖² (− T‖Z x‖²) one O(n N) term per push, where the
  // full mat-vec was O(N²) (issue #12). Either part is recomputed from its matrix when the tracker's x
  // changed (q_x_) or it is marked invalid.
  double rayleighQuotient() noexcept;
  void keepWindowQuotient() noexcept;       // q_se_ = xᵀ(S + E)x unless kept for the current x and S + E
  double rayleighMargin() const noexcept;  // a rejection needs xᵀΘ_k x ≤ bar − this
  void syncRayleigh() noexcept;
  double q_se_ = 0.0, q_c_ = 0.0;
  bool q_se_ok_ = false, q_c_ok_ = false;
  std::uint64_t q_x_ = 0;
  VectorX px_;  // Φ_f x or Z x (max(n, kernels::kMaxRows))
  MatrixX phi_s_;  // D Φ_f, D τ_f of a weighted push where the fused rank update does not apply (n × N, n)
  VectorX tau_s_;

  int n_, N_;
  Options opt_;
  int K_ = 1;
  int packed_size_ = 0;  // N(N+1)/2 + N doubles per ring slot
  VectorX ring_;         // (K-1) slots
  int ring_count_ = 0;   // complete blocks stored (≤ K-1)
  int ring_oldest_ = 0;  // slot of the oldest block once the ring is full
  int fill_ = 0;         // samples in the current block
  MatrixX C_;            // current block Θ (lower triangle)
  VectorX c_;            // current block N
  MatrixX S_, E_;        // complete blocks: sum and Neumaier compensation (lower triangle)
  VectorX s_, e_;
  MatrixX SE_;           // S + E (lower triangle), rounded once per block: Θ_k = (S + E) + C
  VectorX se_;           // s + e: N_k = (s + e) + c
  void assembleLower() const noexcept;  // lower triangle of Θ_k
  void assembleTheta() const noexcept;  // both triangles
  mutable MatrixX theta_;  // cache of Θ_k: lower triangle valid when !theta_stale_, upper when !upper_stale_
  mutable bool theta_stale_ = false, upper_stale_ = false;
  VectorX nvec_;
  mutable MatrixX theta_e_;            // lower triangle valid; the strict upper one when theta_e_mirrored_
  mutable bool theta_e_mirrored_ = true;
  void mirrorThetaE() const noexcept;
  VectorX n_e_;
  double sigma_e_ = 0.0;
  std::int64_t version_ = 0;
  std::int64_t pushes_ = 0, checks_ = 0, certified_ = 0, quick_rejections_ = 0, skipped_ = 0;
  MinEigenTracker tracker_;
  Eval eval_ = Eval::Idle;  // the check being evaluated, on the candidate (Θ_k, N_k) snapshot
  MatrixX cand_;
  VectorX cand_n_;
  double cand_bar_ = 0.0;       // the bar of the running check, fixed at its start (aging moves bar())
  std::int64_t cand_push_ = 0;  // push of the running check (t_e if it wins)
  // Expiry (Options::expiry): score_ is the σ_e the bar ages from (σ_e after a selection, 0 after a restart).
  double score_ = 0.0;
  std::int64_t selected_at_ = 0;   // push of the check that selected Θ_e
  std::int64_t armed_from_ = 0;    // the restart test runs from this push on
  StagedCholesky fit_chol_;        // Θ_e = L Lᵀ for W_e
  std::int64_t fit_pending_ = -1;  // the version being factored (-1: none)
  std::int64_t fit_version_ = -1;  // the version w_e_ belongs to
  VectorX w_e_, fit_n_, r_;        // W_e, the N_e being solved for, and N_k − Θ_k W_e
  double delta_ = 0.0, delta_max_ = 0.0, cusum_ = 0.0;
  std::int64_t restarts_ = 0;
  std::int64_t settle_left_ = 0;  // pushes the window still skips after a restart (Expiry::settle)
};

}  // namespace rclrc
