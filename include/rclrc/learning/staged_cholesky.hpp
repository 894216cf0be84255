#pragma once
// Cholesky factorization whose O(N³) work can be spread over several control periods.
#include <vector>

#include "rclrc/spatial/spatial.hpp"

namespace rclrc {

/// A - s I = L Lᵀ (lower triangle of A read), by a left-looking blocked Cholesky in column panels, split into
/// `stages` stages whose heaviest is as light as the panels allow (the panel costs are modelled from N alone,
/// panelCost(), so the split is fixed at construction; the split changes no arithmetic). start() copies the
/// matrix (O(N²)); each advance() factors the next stage's panels; after `stages` calls the factor is ready.
/// With one stage, start() + advance() is an ordinary LLT.
///
/// Left-looking: panel [j, j+b) first receives the update A(j:, j:j+b) -= L(j:, :j) L(j:j+b, :j)ᵀ from all
/// the panels before it, then its b×b diagonal block is factored and the rows below are solved against it.
/// Its update (N-j) j b peaks mid-matrix instead of at the first panel (as right-looking would); with the
/// fixed costs of a panel and the solve below, the panels of N = 64 take 0.33–0.76 µs each, flatter than the
/// update alone, and the stages balance to within about one panel. The factorization fails at the first pivot
/// that is not positive and finite: that is the certificate λ_min(A) ≤ s (to rounding), found early when the
/// failing pivot comes early.
///
/// Constructed with `inverse_capable` (where the AVX2 kernels are present and N ≤ kernels::kMaxInverseN; the
/// N × N buffer of L⁻¹ exists only then) and started with `inverse`, a ready factor can go on to form Z = L⁻¹,
/// block of 8 columns by block (N³/6 multiply-adds, in min(stages(), ⌈N/8⌉) stages of about equal work, split at
/// column granularity: each column is formed from L alone, so the split changes no bits; advanceInverse()). Once
/// Z is complete, solveInPlace() is b ← Zᵀ(Z b): two mat-vecs whose elements do not wait on each other, where
/// the two substitutions are chains of N dependent steps (issue #12: the law's solve was an eighth of the control
/// step). Until then it solves by substitution; the two differ by rounding.
///
/// No method allocates after construction; copies between objects of equal N do not allocate.
class StagedCholesky {
 public:
  enum class State { Empty, Factoring, Ready, Failed };

  explicit StagedCholesky(int N, int stages = 1, int panel = 8, bool inverse_capable = false);

  /// Begin factoring A - shift·I (reads the lower triangle of A, N×N); with `inverse`, the ready factor may
  /// then form L⁻¹ (see above). Discards any previous factor and inverse.
  void start(const Eigen::Ref<const MatrixX>& A, double shift = 0.0, bool inverse = false) noexcept;
  /// Factor the next stage; returns the state after it (Factoring until the last stage, then Ready, or
  /// Failed). A no-op outside Factoring.
  State advance() noexcept;
  /// Factor all remaining stages.
  State finish() noexcept;
  State state() const noexcept { return state_; }
  bool ready() const noexcept { return state_ == State::Ready; }

  /// b ← (L Lᵀ)⁻¹ b. Requires ready(); size N.
  void solveInPlace(Eigen::Ref<VectorX> b) const noexcept;
  /// The factor L (lower triangle; the strict upper triangle holds no meaning).
  const MatrixX& matrixL() const noexcept { return L_; }

  int size() const noexcept { return static_cast<int>(L_.rows()); }
  int stages() const noexcept { return static_cast<int>(stage_end_.size()); }
  int stagesDone() const noexcept { return stage_; }

  /// Stages of L⁻¹ after start(A, s, true): 0 unless inverse-capable where the kernels can form it (then
  /// `inverse` is ignored).
  int inverseStages() const noexcept { return static_cast<int>(inv_stage_end_.size()); }
  /// Column of Z after the last one of each inverse stage (increasing, the last is N).
  const std::vector<int>& inverseStageEnds() const noexcept { return inv_stage_end_; }
  int inverseStagesDone() const noexcept { return inv_stage_; }
  /// True when the factor is ready, was started with `inverse`, and L⁻¹ is not complete yet.
  bool inversePending() const noexcept {
    return state_ == State::Ready && want_inverse_ && inv_stage_ < inverseStages();
  }
  /// Form the next stage of L⁻¹; a no-op unless inversePending(). With `defer` (a factor about to be replaced),
  /// a stage that does not complete L⁻¹ is only counted, and its columns are formed by the next call that is
  /// not deferred or completes L⁻¹: hasInverse(), and Z once complete, are the same after every call as
  /// without it (each column is formed from L alone), and the work is saved when start() or a swap comes first.
  void advanceInverse(bool defer = false) noexcept;
  /// True when L⁻¹ is complete: solveInPlace() then goes through it.
  bool hasInverse() const noexcept {
    return state_ == State::Ready && want_inverse_ && inv_stage_ == inverseStages();
  }
  /// Z = L⁻¹ (lower, zeros above the diagonal); meaningful when hasInverse().
  const MatrixX& inverseL() const noexcept { return Z_; }
  /// Column after the last panel of each stage (increasing, the last is N).
  const std::vector<int>& stageEnds() const noexcept { return stage_end_; }
  /// The stage plan's cost model, in multiply-add units: panel [j, j+b) of an N × N factor, and start()'s copy
  /// (counted in the first stage).
  static double panelCost(int N, int j, int b) noexcept;
  static double startCost(int N) noexcept;
  std::size_t memoryBytes() const noexcept;

 private:
  bool factorPanel(int j, int b) noexcept;

  MatrixX L_;
  VectorX inv_diag_;  // 1 / L(j, j), for the solve
  MatrixX Z_;         // L⁻¹ when want_inverse_ (allocated at construction when inverse-capable)
  int panel_;
  std::vector<int> stage_end_;      // first panel column after each stage
  std::vector<int> inv_stage_end_;  // first column of Z after each inverse stage
  int stage_ = 0, inv_stage_ = 0;
  int inv_formed_ = 0;  // inverse stages whose columns are formed (≤ inv_stage_: the rest deferred)
  bool want_inverse_ = false;
  State state_ = State::Empty;
};

}  // namespace rclrc
