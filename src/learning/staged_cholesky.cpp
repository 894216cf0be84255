#include "rclrc/learning/staged_cholesky.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "kernels.hpp"

namespace rclrc {

StagedCholesky::StagedCholesky(int N, int stages, int panel, bool inverse_capable) : panel_(panel) {
  if (N < 1) throw std::invalid_argument("StagedCholesky: N must be >= 1, got " + std::to_string(N));
  if (stages < 1)
    throw std::invalid_argument("StagedCholesky: stages must be >= 1, got " + std::to_string(stages));
  if (panel < 1)
    throw std::invalid_argument("StagedCholesky: panel must be >= 1, got " + std::to_string(panel));
  L_ = MatrixX::Zero(N, N);
  inv_diag_ = VectorX::Zero(N);
  // Work of panel [j, j+b) in multiply-add units, fitted to per-panel timings of the AVX2 kernels for N = 64,
  // b = 8 (BM_ExcitationCheck/llt_panel/*: 0.50 0.70 0.75 0.76 0.74 0.64 0.51 0.33 µs; llt_start 0.43 µs;
  // docs/speed.md): panelCost() below; start()'s copy, startCost(), runs in the first stage's period and
  // counts in it. The stages are the contiguous split of the panels with the least heaviest stage (exact,
  // over at most N/b panels), every stage at least one panel: the heaviest stage bounds the periods that
  // carry one.
  std::vector<int> starts;
  std::vector<double> cost;
  for (int j = 0; j < N; j += panel) {
    starts.push_back(j);
    cost.push_back(panelCost(N, j, std::min(panel, N - j)) + (j == 0 ? startCost(N) : 0.0));
  }
  const int P = static_cast<int>(starts.size());
  const int S = std::min<int>(stages, P);
  std::vector<double> prefix(static_cast<std::size_t>(P) + 1, 0.0);
  for (int p = 0; p < P; ++p)
    prefix[static_cast<std::size_t>(p) + 1] = prefix[static_cast<std::size_t>(p)] + cost[static_cast<std::size_t>(p)];
  // worst[s][p]: the least heaviest stage over splits of panels [0, p) into s stages; from[s][p]: where its last
  // stage starts (the first such split in the order searched).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> worst(static_cast<std::size_t>(S) + 1,
                                         std::vector<double>(static_cast<std::size_t>(P) + 1, inf));
  std::vector<std::vector<int>> from(static_cast<std::size_t>(S) + 1,
                                     std::vector<int>(static_cast<std::size_t>(P) + 1, 0));
  worst[0][0] = 0.0;
  for (int st = 1; st <= S; ++st)
    for (int p = st; p <= P; ++p)
      for (int q = st - 1; q < p; ++q) {
        const double w = std::max(worst[static_cast<std::size_t>(st) - 1][static_cast<std::size_t>(q)],
                                  prefix[static_cast<std::size_t>(p)] - prefix[static_cast<std::size_t>(q)]);
        if (w < worst[static_cast<std::size_t>(st)][static_cast<std::size_t>(p)]) {
          worst[static_cast<std::size_t>(st)][static_cast<std::size_t>(p)] = w;
          from[static_cast<std::size_t>(st)][static_cast<std::size_t>(p)] = q;
        }
      }
  stage_end_.assign(static_cast<std::size_t>(S), N);
  for (int st = S, p = P; st >= 1; --st) {
    stage_end_[static_cast<std::size_t>(st) - 1] = p == P ? N : starts[static_cast<std::size_t>(p)];
    p = from[static_cast<std::size_t>(st)][static_cast<std::size_t>(p)];
  }
  // The inverse's plan: as many stages (the count fixes when L⁻¹ is complete), column c costing about (N − c)²/2
  // multiply-adds, every stage ending at the column where the running work first reaches its share. Each column
  // of Z is formed from L alone, whatever block of 8 it is formed in (the rows above its diagonal add exact
  // zeros), so the split changes no bits; at column granularity the heaviest stage of N = 64 does 27 % of the
  // work, where blocks of 8 gave the first 33 %.
  if (inverse_capable && kernels::avx2() && N <= kernels::kMaxInverseN) {
    Z_ = MatrixX::Zero(N, N);
    const int S2 = std::min(S, (N + 7) / 8);
    double inv_total = 0.0;
    for (int c = 0; c < N; ++c) inv_total += double(N - c) * (N - c);
    double acc = 0.0;
    for (int c = 0; c < N; ++c) {
      acc += double(N - c) * (N - c);
      const int done = static_cast<int>(inv_stage_end_.size());
      if (c + 1 == N || (done < S2 - 1 && acc >= inv_total * (done + 1) / S2)) inv_stage_end_.push_back(c + 1);
    }
  }
}

void StagedCholesky::start(const Eigen::Ref<const MatrixX>& A, double shift, bool inverse) noexcept {
  assert(A.rows() == L_.rows() && A.cols() == L_.cols());
  const Eigen::Index N = L_.rows();
  for (Eigen::Index j = 0; j < N; ++j) L_.col(j).tail(N - j) = A.col(j).tail(N - j);
  L_.diagonal().array() -= shift;
  stage_ = inv_stage_ = inv_formed_ = 0;
  want_inverse_ = inverse && !inv_stage_end_.empty();
  state_ = State::Factoring;
}

// The left-looking update (N-j) j b, the diagonal block b³/6, the solve of the rows below (N-j-b) b²/2 weighted
// 3.7 (a chain of dependent substitutions), and 32 b² per panel (kernel calls, the scalar diagonal block's square
// roots and divisions).
double StagedCholesky::panelCost(int N, int j, int b) noexcept {
  const double n = N, jj = j, bb = b;
  return (n - jj) * jj * bb + bb * bb * bb / 6.0 + 3.7 * (n - jj - bb) * bb * bb / 2.0 + 32.0 * bb * bb;
}

double StagedCholesky::startCost(int N) noexcept { return 2.0 * N * (N + 1.0); }  // the copy of N(N+1)/2

bool StagedCholesky::factorPanel(int j, int b) noexcept {
  const int N = static_cast<int>(L_.rows());
  const int below = N - j - b;
  // Eigen's small block products and triangular solve were 15 % of a control step (issue #12): AVX2 kernels.
  const bool simd = kernels::avx2() && b <= kernels::kMaxPanel;
  const int ld = static_cast<int>(L_.outerStride());
  if (j > 0) {  // update from the panels already factored
    if (simd)
      kernels::cholPanelUpdateAvx2(N, j, b, L_.data(), ld);
    else
      L_.block(j, j, N - j, b).noalias() -= L_.block(j, 0, N - j, j) * L_.block(j, 0, b, j).transpose();
  }
  // Diagonal block, unblocked (lower).
  for (int c = j; c < j + b; ++c) {
    double d = L_(c, c);
    for (int k = j; k < c; ++k) d -= L_(c, k) * L_(c, k);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    d = std::sqrt(d);
    L_(c, c) = d;
    inv_diag_[c] = 1.0 / d;
    for (int r = c + 1; r < j + b; ++r) {
      double v = L_(r, c);
      for (int k = j; k < c; ++k) v -= L_(r, k) * L_(c, k);
      L_(r, c) = v / d;
    }
  }
  // Rows below: X L_Dᵀ = A_below.
  if (below > 0 && simd)
    kernels::cholPanelSolveAvx2(N, j, b, L_.data(), ld);
  else if (below > 0)
    L_.block(j, j, b, b)
        .triangularView<Eigen::Lower>()
        .transpose()
        .solveInPlace<Eigen::OnTheRight>(L_.block(j + b, j, below, b));
  return true;
}

StagedCholesky::State StagedCholesky::advance() noexcept {
  if (state_ != State::Factoring) return state_;
  const int N = static_cast<int>(L_.rows());
  const int begin = stage_ == 0 ? 0 : stage_end_[static_cast<std::size_t>(stage_ - 1)];
  const int end = stage_end_[static_cast<std::size_t>(stage_)];
  for (int j = begin; j < end; j += panel_) {
    if (!factorPanel(j, std::min(panel_, N - j))) {
      state_ = State::Failed;
      return state_;
    }
  }
  ++stage_;
  if (stage_ == stages()) state_ = State::Ready;
  return state_;
}

void StagedCholesky::advanceInverse(bool defer) noexcept {
  if (!inversePending()) return;
  ++inv_stage_;
  if (defer && inv_stage_ < inverseStages()) return;  // counted; formed with a later stage (or dropped)
  // The columns of the stages counted since the last formed ones, in one call: each column is formed from L
  // alone, whatever block of 8 the call puts it in, so this is the stages' own calls bit for bit.
  const int c0 = inv_formed_ == 0 ? 0 : inv_stage_end_[static_cast<std::size_t>(inv_formed_ - 1)];
  const int c1 = inv_stage_end_[static_cast<std::size_t>(inv_stage_ - 1)];
  kernels::lowerInverseColumnsAvx2(static_cast<int>(L_.rows()), L_.data(), static_cast<int>(L_.outerStride()),
                                   inv_diag_.data(), c0, c1, Z_.data(), static_cast<int>(Z_.outerStride()));
  inv_formed_ = inv_stage_;
}

StagedCholesky::State StagedCholesky::finish() noexcept {
  while (state_ == State::Factoring) advance();
  return state_;
}

void StagedCholesky::solveInPlace(Eigen::Ref<VectorX> b) const noexcept {
  assert(ready() && b.size() == L_.rows());
  if (hasInverse() && b.innerStride() == 1) {  // hasInverse() implies the AVX2 kernels
    kernels::lowerInverseSolveAvx2(static_cast<int>(L_.rows()), Z_.data(), static_cast<int>(Z_.outerStride()),
                                   b.data());
    return;
  }
  if (kernels::avx2() && b.innerStride() == 1) {  // Eigen's triangular solves are a sixth of the step (issue #12)
    kernels::cholSolveAvx2(static_cast<int>(L_.rows()), L_.data(), static_cast<int>(L_.outerStride()),
                           inv_diag_.data(), b.data());
    return;
  }
  L_.triangularView<Eigen::Lower>().solveInPlace(b);
  L_.triangularView<Eigen::Lower>().adjoint().solveInPlace(b);
}

std::size_t StagedCholesky::memoryBytes() const noexcept {
  return sizeof(*this) + sizeof(double) * static_cast<std::size_t>(L_.size() + inv_diag_.size() + Z_.size()) +
         sizeof(int) * (stage_end_.capacity() + inv_stage_end_.capacity());
}

}  // namespace rclrc
