// Excitation memory and data selection (paper eqs. (7), (9); NOTES §6).
#include "rclrc/learning/excitation_memory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "rank_update.hpp"

namespace rclrc {

namespace {

[[noreturn]] void badOption(const std::string& what) {
  throw std::invalid_argument("ExcitationMemory: " + what);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// MinEigenTracker

MinEigenTracker::MinEigenTracker(int N, int max_iterations, double tolerance, int stages)
    : max_iterations_(max_iterations), tolerance_(tolerance), chol_(N, stages), eig_(N), x_(N), y_(N) {
  if (max_iterations < 1)
    throw std::invalid_argument("MinEigenTracker: max_iterations must be >= 1, got " +
                                std::to_string(max_iterations));
  if (!(tolerance > 0.0))
    throw std::invalid_argument("MinEigenTracker: tolerance must be positive, got " +
                                std::to_string(tolerance));
  reset();
}

void MinEigenTracker::reset() noexcept {
  x_.setConstant(1.0 / std::sqrt(static_cast<double>(x_.size())));
  y_.setZero();
  ++x_version_;
  delta_prev_ = 0.0;
  last_iterations_ = 0;
  last_fell_back_ = false;
  fallbacks_ = 0;
}

void MinEigenTracker::setWarmStart(const Eigen::Ref<const VectorX>& x) noexcept {
  assert(x.size() == x_.size());
  x_ = x / x.norm();
  ++x_version_;
}

bool MinEigenTracker::rejectByRayleigh(const MatrixX& A, double shift) noexcept {
  return quadraticForm(A) <= shift;  // λ_min(A) ≤ xᵀAx for unit x
}

double MinEigenTracker::quadraticForm(const MatrixX& A) noexcept {
  assert(A.rows() == x_.size() && A.cols() == x_.size());
  if (kernels::avx2() && A.outerStride() >= A.rows())  // Eigen's SSE2 product was a fifth of a checking push
    kernels::symvLowerAvx2(static_cast<int>(A.rows()), A.data(), static_cast<int>(A.outerStride()), x_.data(),
                           y_.data());
  else
    y_.noalias() = A.selfadjointView<Eigen::Lower>() * x_;
  return x_.dot(y_);
}

void MinEigenTracker::beginCertify(const MatrixX& A, double shift) noexcept {
  assert(A.rows() == x_.size() && A.cols() == x_.size());
  chol_.start(A, shift);
}

bool MinEigenTracker::certifyAbove(const MatrixX& A, double shift) noexcept {
  beginCertify(A, shift);
  return chol_.finish() == StagedCholesky::State::Ready;
}

void MinEigenTracker::beginRefine() noexcept {
  delta_prev_ = std::numeric_limits<double>::infinity();
  last_iterations_ = 0;
  last_fell_back_ = false;
}

double MinEigenTracker::refine(const MatrixX& A, double shift) noexcept {
  beginRefine();
  double lambda = 0.0;
  refineStep(A, shift, max_iterations_, lambda);
  return lambda;
}

bool MinEigenTracker::refineStep(const MatrixX& A, double shift, int iterations, double& lambda) noexcept {
  // Power iteration on (A - sI)^{-1}, whose dominant eigenvalue is 1/(λ_min - s) since A - sI > 0.
  assert(chol_.ready() && iterations >= 1);
  for (int i = 0; i < iterations && last_iterations_ < max_iterations_; ++i) {
    y_ = x_;
    chol_.solveInPlace(y_);
    const double yy = y_.squaredNorm();
    const double delta = x_.dot(y_) / yy;  // Rayleigh quotient of A - sI at y: λ_min - s, from above
    lambda = shift + delta;
    // Residual of (A - sI) at ŷ = y/‖y‖: (A - sI)ŷ = x/‖y‖, so r = (x - δ y)/‖y‖; |δ - (λ_min - s)| ≤ ‖r‖.
    const double ynorm = std::sqrt(yy);
    double r2 = 0.0;
    for (Eigen::Index k = 0; k < x_.size(); ++k) {
      const double rk = x_[k] - delta * y_[k];
      r2 += rk * rk;
    }
    x_ = y_ / ynorm;
    ++x_version_;
    ++last_iterations_;
    if (!std::isfinite(lambda)) {
      last_iterations_ = max_iterations_;
      break;
    }
    // Rigorous stop: the error is at most ‖r‖ (and ‖r‖²/gap). Heuristic stop: the Rayleigh quotient, whose
    // error falls as the square of the eigenvector's, has stagnated far below the target.
    if (std::sqrt(r2) / ynorm <= tolerance_ * std::abs(lambda)) return true;
    if (std::abs(delta - delta_prev_) <= 1e-2 * tolerance_ * std::abs(lambda)) return true;
    delta_prev_ = delta;
  }
  if (last_iterations_ < max_iterations_) return false;  // more iterations to come
  // Not converged (clustered λ_min or a poor start): full solve, bounded cost.
  last_fell_back_ = true;
  ++fallbacks_;
  if (!x_.allFinite()) {
    x_.setConstant(1.0 / std::sqrt(static_cast<double>(x_.size())));
    ++x_version_;
  }
  lambda = eigensolverMin(A);
  return true;
}

double MinEigenTracker::eigensolverMin(const MatrixX& A) noexcept {
  eig_.compute(A, Eigen::EigenvaluesOnly);
  return eig_.info() == Eigen::Success ? eig_.eigenvalues()[0] : -std::numeric_limits<double>::infinity();
}

std::size_t MinEigenTracker::memoryBytes() const noexcept {
  const std::size_t N = static_cast<std::size_t>(x_.size());
  // Cholesky factor (counted by chol_); eigensolver: eigenvector workspace N², eigenvalues, subdiagonal,
  // Householder coefficients; x, y.
  return sizeof(*this) - sizeof(chol_) + chol_.memoryBytes() + sizeof(double) * (N * N + 5 * N);
}

// ---------------------------------------------------------------------------------------------------------
// ExcitationMemory

ExcitationMemory::ExcitationMemory(int n, int N, const Options& options)
    : n_(n),
      N_(N),
      opt_(options),
      tracker_(N > 0 ? N : 1, options.max_iterations, options.tolerance,
               options.stages > 0 ? options.stages : 1),
      fit_chol_(N > 0 ? N : 1, options.stages > 0 ? options.stages : 1) {
  if (n < 1) badOption("n must be >= 1, got " + std::to_string(n));
  if (N < 1) badOption("N must be >= 1, got " + std::to_string(N));
  if (!(opt_.dt > 0.0) || !std::isfinite(opt_.dt))
    badOption("dt must be positive, got " + std::to_string(opt_.dt));
  if (!(opt_.window > 0.0) || !std::isfinite(opt_.window))
    badOption("window must be positive, got " + std::to_string(opt_.window));
  if (opt_.block_steps < 1) badOption("block_steps must be >= 1, got " + std::to_string(opt_.block_steps));
  if (opt_.check_every < 1) badOption("check_every must be >= 1, got " + std::to_string(opt_.check_every));
  if (opt_.stages < 1) badOption("stages must be >= 1, got " + std::to_string(opt_.stages));
  if (opt_.iterations_per_push < 0)
    badOption("iterations_per_push must be >= 0, got " + std::to_string(opt_.iterations_per_push));
  if (!(opt_.selection_margin >= 0.0) || !std::isfinite(opt_.selection_margin))
    badOption("selection_margin must be a finite number >= 0, got " + std::to_string(opt_.selection_margin));
  if (!(opt_.sigma >= 0.0) || !std::isfinite(opt_.sigma))
    badOption("sigma must be >= 0, got " + std::to_string(opt_.sigma));
  if (!(opt_.expiry.rate >= 0.0) || !std::isfinite(opt_.expiry.rate))
    badOption("expiry.rate must be a finite number >= 0, got " + std::to_string(opt_.expiry.rate));
  if (!(opt_.expiry.restart_threshold >= 0.0) || !std::isfinite(opt_.expiry.restart_threshold))
    badOption("expiry.restart_threshold must be a finite number >= 0, got " +
              std::to_string(opt_.expiry.restart_threshold));
  if (!(opt_.expiry.settle >= 0.0) || !std::isfinite(opt_.expiry.settle) || opt_.expiry.settle > 1e6)
    badOption("expiry.settle must be a finite number in [0, 1e6] s, got " +
              std::to_string(opt_.expiry.settle));
  const double blocks = opt_.window / (opt_.block_steps * opt_.dt);
  if (!(blocks * (1.0 + 1e-9) >= 1.0))
    badOption("window (" + std::to_string(opt_.window) + " s) is shorter than one block (" +
              std::to_string(opt_.block_steps) + " x " + std::to_string(opt_.dt) + " s)");
  if (blocks > 1e9) badOption("window / (block_steps * dt) is too large");
  K_ = static_cast<int>(std::floor(blocks * (1.0 + 1e-9)));
  packed_size_ = N * (N + 1) / 2 + N;
  ring_.resize(static_cast<Eigen::Index>(K_ - 1) * packed_size_);
  C_.resize(N, N);
  S_.resize(N, N);
  E_.resize(N, N);
  SE_.resize(N, N);
  se_.resize(N);
  theta_.resize(N, N);
  theta_e_.resize(N, N);
  c_.resize(N);
  s_.resize(N);
  e_.resize(N);
  nvec_.resize(N);
  n_e_.resize(N);
  cand_.resize(N, N);
  cand_n_.resize(N);
  w_e_.resize(N);
  fit_n_.resize(N);
  r_.resize(N);
  px_.resize(std::max(n, kernels::kMaxRows));
  phi_s_ = MatrixX::Zero(n, N);
  tau_s_ = VectorX::Zero(n);
  reset();
}

void ExcitationMemory::clearWindow() noexcept {
  ring_count_ = 0;
  ring_oldest_ = 0;
  fill_ = 0;
  C_.setZero();
  c_.setZero();
  S_.setZero();
  E_.setZero();
  SE_.setZero();
  s_.setZero();
  e_.setZero();
  se_.setZero();
  nvec_.setZero();
  q_se_ok_ = q_c_ok_ = false;
}

void ExcitationMemory::reset() noexcept {
  ring_.setZero();
  clearWindow();
  theta_.setZero();
  theta_stale_ = upper_stale_ = false;
  theta_e_.setZero();
  theta_e_mirrored_ = true;
  n_e_.setZero();
  sigma_e_ = 0.0;
  version_ = 0;
  pushes_ = checks_ = certified_ = quick_rejections_ = skipped_ = 0;
  tracker_.reset();
  eval_ = Eval::Idle;
  cand_.setZero();
  cand_n_.setZero();
  cand_bar_ = 0.0;
  cand_push_ = 0;
  score_ = 0.0;
  selected_at_ = 0;
  armed_from_ = std::numeric_limits<std::int64_t>::max();
  fit_pending_ = fit_version_ = -1;
  w_e_.setZero();
  fit_n_.setZero();
  r_.setZero();
  delta_ = std::numeric_limits<double>::quiet_NaN();
  delta_max_ = cusum_ = 0.0;
  restarts_ = settle_left_ = 0;
}

void ExcitationMemory::setExpiry(const Expiry& expiry) noexcept {
  assert(expiry.rate >= 0.0 && std::isfinite(expiry.rate));
  assert(expiry.restart_threshold >= 0.0 && std::isfinite(expiry.restart_threshold));
  assert(expiry.settle >= 0.0 && expiry.settle <= 1e6);
  if (!(expiry.restart_threshold > 0.0)) cusum_ = 0.0;
  opt_.expiry = expiry;
}

int ExcitationMemory::windowSteps() const noexcept {
  return ring_count_ * opt_.block_steps + fill_;
}

void ExcitationMemory::closeBlock() noexcept {
  // The ring takes the block (C, c), the oldest block leaves it; the window sum (S, E) follows by Neumaier
  // summation (−oldest, then +block, element by element: drift-free over any run), and S + E is rounded once
  // for the pushes of the next block; the block's lower triangle is zeroed for the next one (its upper triangle
  // stays zero: the rank updates write the lower one). One pass (kernels::compensatedShift).
  const int R = K_ - 1;  // ring slots for complete blocks
  if (R > 0) {
    int slot = 0;
    bool full = false;
    if (ring_count_ == R) {
      slot = ring_oldest_;
      full = true;
      ring_oldest_ = (ring_oldest_ + 1) % R;
    } else {
      slot = ring_count_++;
    }
    double* p = ring_.data() + static_cast<Eigen::Index>(slot) * packed_size_;
    for (int j = 0; j < N_; ++j) {
      const int m = N_ - j;
      kernels::compensatedShift(m, S_.col(j).data() + j, E_.col(j).data() + j, SE_.col(j).data() + j, p,
                                C_.col(j).data() + j, full);
      p += m;
    }
    kernels::compensatedShift(N_, s_.data(), e_.data(), se_.data(), p, c_.data(), full);  // and zeroes (C, c)
  } else {
    C_.setZero();
    c_.setZero();
  }
  fill_ = 0;
  syncRayleigh();
  q_se_ok_ = false;  // S + E moved
  q_c_ = 0.0;        // C is zero
  q_c_ok_ = true;
}

void ExcitationMemory::syncRayleigh() noexcept {
  if (q_x_ == tracker_.vectorVersion()) return;
  q_x_ = tracker_.vectorVersion();
  q_se_ok_ = q_c_ok_ = false;
}

double ExcitationMemory::rayleighMargin() const noexcept {
  // Above the Cholesky's backward error (N² ε tr|Θ_k| bounds it) and the quotient's own rounding: a rejected
  // check is one whose certificate would fail too, so a selection depends on Θ_k alone, not on how the
  // quotient was reached (kept or recomputed, a check spread or not). 2N reads.
  double tr = 0.0;
  for (int i = 0; i < N_; ++i) tr += std::abs(SE_(i, i)) + std::abs(C_(i, i));
  return static_cast<double>(N_) * N_ * std::numeric_limits<double>::epsilon() * tr;
}

void ExcitationMemory::keepWindowQuotient() noexcept {
  syncRayleigh();
  if (!q_se_ok_) {
    q_se_ = tracker_.quadraticForm(SE_);
    q_se_ok_ = true;
  }
}

double ExcitationMemory::rayleighQuotient() noexcept {
  keepWindowQuotient();
  if (!q_c_ok_) {
    q_c_ = tracker_.quadraticForm(C_);
    q_c_ok_ = true;
  }
  return q_se_ + q_c_;
}

bool ExcitationMemory::push(const Eigen::Ref<const MatrixX>& Phi_f, const Eigen::Ref<const VectorX>& tau_f,
                            bool accept, const MatrixX* Z, const VectorX* row_scale) noexcept {
  assert(Phi_f.rows() == n_ && Phi_f.cols() == N_ && tau_f.size() == n_);
  assert(!(Z && row_scale) && (!row_scale || row_scale->size() == n_));
  if (settle_left_ > 0) {  // after a restart: the sample still carries the old plant through the filters
    --settle_left_;
    return false;
  }
  if (fill_ == opt_.block_steps) closeBlock();
  if (K_ > 1) {
    // The slot the next block's close reads and writes has not been touched for τ_d (the ring is larger than
    // the caches), or, while the window fills, not since reset(): bring it in over this block's pushes, a few
    // cache lines each, so that the close does not wait on memory (issue #12, the step's p99; while the window
    // filled, a close in the period of a check's Cholesky stage took 3 µs more than the stage alone).
    const int slot = ring_count_ == K_ - 1 ? ring_oldest_ : ring_count_;
    const Eigen::Index lines = (static_cast<Eigen::Index>(packed_size_) * 8 + 63) / 64;
    const Eigen::Index per = (lines + opt_.block_steps - 1) / opt_.block_steps;
    const char* base = reinterpret_cast<const char*>(ring_.data() + static_cast<Eigen::Index>(slot) * packed_size_);
    for (Eigen::Index l = fill_ * per; l < std::min<Eigen::Index>(lines, (fill_ + 1) * per); ++l)
      __builtin_prefetch(base + 64 * l, 1, 3);
  }
  // Current block: C += T Φ_fᵀ Φ_f (lower triangle), c += T Φ_fᵀ τ_f (eq. (7), rectangle rule); the step's
  // largest kernel (issue #12). With a bias correction, C −= T ZᵀZ.
  if (row_scale && !kernels::rankUpdateAndProductFused(n_, N_)) {  // the weighted rows as a copy
    phi_s_.noalias() = row_scale->asDiagonal() * Phi_f;
    tau_s_ = row_scale->cwiseProduct(tau_f);
    kernels::rankUpdateLowerAndProduct(C_, phi_s_, opt_.dt, tau_s_, c_);
  } else {  // both from one transpose of Φ_f, weighted there when row_scale is given
    kernels::rankUpdateLowerAndProduct(C_, Phi_f, opt_.dt, tau_f, c_,
                                       row_scale ? row_scale->data() : nullptr);
  }
  if (Z) {
    assert(Z->cols() == N_ && Z->rows() <= kernels::kMaxRows);
    kernels::rankUpdateLower(C_, *Z, -opt_.dt);
  }
  syncRayleigh();
  if (q_c_ok_ && version_ > 0) {  // xᵀC x follows the update (no quotient is needed before a selection)
    const VectorX& x = tracker_.eigenvector();
    auto p = px_.head(n_);
    kernels::gemv(Phi_f, x, p, false);  // p = Φ_f x, Eigen's bits
    if (row_scale) p.array() *= row_scale->array();  // (D Φ_f) x, the same bits on every path
    q_c_ += opt_.dt * p.squaredNorm();
    if (Z) {
      auto pz = px_.head(Z->rows());
      kernels::gemv(*Z, x, pz, false);
      q_c_ -= opt_.dt * pz.squaredNorm();
    }
  } else {
    q_c_ok_ = false;
  }
  ++fill_;
  ++pushes_;
  nvec_ = se_ + c_;  // = (s + e) + c
  theta_stale_ = upper_stale_ = true;  // Θ_k is assembled on demand: most pushes never need it

  if (opt_.expiry.restart_threshold > 0.0) {  // expiry: the stored fit W_e, then the test on this window
    advanceFit();
    if (pushes_ % opt_.check_every == 0 && restartTest()) {
      restart();
      return false;
    }
  }
  if (eval_ == Eval::Idle && version_ > 0 && fill_ >= 2 && pushes_ % opt_.check_every != 0) {
    // xᵀ(S + E)x for the next check's quotient, in a push that neither checks nor closes a block: the same
    // product of the same S + E and x that the check would form (both change only at a close or a refined
    // check, which mark it stale), so the same bits, out of the check's period (with the Cholesky's copy and
    // first stage, the heaviest of a check; docs/speed.md).
    keepWindowQuotient();
  }
  if (eval_ != Eval::Idle) {  // a spread check is running: advance it; a check due now is skipped
    if (accept && pushes_ % opt_.check_every == 0) ++skipped_;
    return evaluate();
  }
  if (!accept || pushes_ % opt_.check_every != 0) return false;
  // Data selection (eq. (9)): keep Θ_k if λ_min(Θ_k) > σ_e. Certify first (cheap on failure).
  ++checks_;
  const double bar = selectionBar();
  cand_bar_ = bar;  // the bar of this check: the certificate is of Θ_k − bar·I
  cand_push_ = pushes_;
  if (version_ > 0 && rayleighQuotient() <= bar - rayleighMargin()) {  // λ_min(Θ_k) ≤ xᵀΘ_k x: most checks
    ++quick_rejections_;                                                // end here (Θ_k is assembled only for
    return false;                                                       // a candidate)
  }
  assembleLower();  // the Cholesky and the eigensolver read the lower triangle only
  // The candidate, kept while its evaluation runs (Θ_k moves on): the assembled lower triangle changes
  // places with the candidate buffer (no copy); the Θ_k cache is re-assembled when next needed.
  cand_.swap(theta_);
  theta_stale_ = upper_stale_ = true;
  cand_n_ = nvec_;
  tracker_.beginCertify(cand_, bar);
  eval_ = Eval::Factoring;
  return evaluate();
}

bool ExcitationMemory::evaluate() noexcept {
  if (eval_ == Eval::Factoring) {
    const StagedCholesky::State st = tracker_.certifyStep();
    if (st == StagedCholesky::State::Failed) {
      eval_ = Eval::Idle;
      return false;
    }
    if (st != StagedCholesky::State::Ready) return false;
    ++certified_;
    tracker_.beginRefine();
    eval_ = Eval::Refining;
    if (tracker_.stages() > 1) return false;  // the last stage took this push's budget
  }
  const int iters = opt_.iterations_per_push > 0 ? opt_.iterations_per_push : opt_.max_iterations;
  double sigma = 0.0;
  const double bar = cand_bar_;  // the check's own bar (σ_e does not change while it runs; its age does)
  if (!tracker_.refineStep(cand_, bar, iters, sigma)) return false;
  eval_ = Eval::Idle;
  if (!(sigma > bar)) return false;
  theta_e_.swap(cand_);  // no allocation: the buffers trade places (cand_ is overwritten at the next check)
  theta_e_mirrored_ = false;  // the candidate's lower triangle; thetaE() mirrors it when first read
  n_e_.swap(cand_n_);
  sigma_e_ = sigma;
  score_ = sigma;
  selected_at_ = cand_push_;
  // The test compares disjoint data: armed once every sample of Θ_e has left the window (K blocks).
  armed_from_ = cand_push_ + static_cast<std::int64_t>(K_) * opt_.block_steps;
  cusum_ = 0.0;
  ++version_;
  return true;
}

void ExcitationMemory::advanceFit() noexcept {
  if (fit_pending_ >= 0) {
    const StagedCholesky::State st = fit_chol_.advance();
    if (st == StagedCholesky::State::Ready) {
      // Θ_e may have been replaced meanwhile: the factor is of the matrix copied at start, N_e likewise.
      w_e_ = fit_n_;
      fit_chol_.solveInPlace(w_e_);
      fit_version_ = w_e_.allFinite() ? fit_pending_ : -1;
      fit_pending_ = -1;
    } else if (st == StagedCholesky::State::Failed) {  // Θ_e singular to rounding: no fit, no test
      fit_pending_ = -1;
      fit_version_ = -1;
    }
    return;
  }
  // Factored only in the pushes before the test arms: a Θ_e replaced within τ_d (the window filling) costs
  // nothing here.
  if (version_ > 0 && fit_version_ != version_ && pushes_ + fit_chol_.stages() >= armed_from_) {
    fit_chol_.start(theta_e_);  // copies Θ_e (lower triangle)
    fit_n_ = n_e_;              // and N_e
    fit_pending_ = version_;
  }
}

bool ExcitationMemory::restartTest() noexcept {
  if (fit_version_ != version_ || pushes_ < armed_from_) return false;
  assembleLower();
  const double tr = theta_.diagonal().sum(), wn = w_e_.norm();
  if (!(tr > 0.0) || !(wn > 0.0)) return false;
  // A window with almost none of the stored data's content cannot testify to a change: in a hold the row
  // weights take the rows near rest out, tr(Θ_k) falls to ~1e-12 of tr(Θ_e), and δ, a ratio of two vanishing
  // sums, fired on the Gen3 (docs/robustness.md). Such checks neither raise nor drain the CUSUM.
  if (!(tr >= kMinWindowShare * theta_e_.diagonal().sum())) return false;
  r_ = nvec_;
  r_.noalias() -= theta_.selfadjointView<Eigen::Lower>() * w_e_;
  delta_ = r_.norm() / (tr * wn);
  if (!std::isfinite(delta_)) return false;
  delta_max_ = std::max(delta_max_, delta_);
  // Page's CUSUM with reference θ: drains while δ < θ, fires after ~1/(δ/θ − 1) checks above it.
  cusum_ = std::max(0.0, cusum_ + delta_ / opt_.expiry.restart_threshold - 1.0);
  return cusum_ >= 1.0;
}

void ExcitationMemory::restart() noexcept {
  // The window (ring slots are overwritten before they are read again) and any running check go; Θ_e, N_e
  // stay in use until the new window's first selection, which the zero bar lets happen at its first check.
  clearWindow();
  theta_stale_ = upper_stale_ = true;
  eval_ = Eval::Idle;
  score_ = 0.0;
  selected_at_ = pushes_;
  armed_from_ = std::numeric_limits<std::int64_t>::max();  // until a selection on the new window
  cusum_ = 0.0;
  ++restarts_;
  settle_left_ = static_cast<std::int64_t>(std::llround(opt_.expiry.settle / opt_.dt));
}

void ExcitationMemory::xi(const Eigen::Ref<const VectorX>& W_hat, Eigen::Ref<VectorX> out) const noexcept {
  assert(W_hat.size() == N_ && out.size() == N_);
  const bool e = excited();
  out = e ? n_e_ : nvec_;
  out.noalias() -= (e ? thetaE() : theta()) * W_hat;
}

void ExcitationMemory::mirrorThetaE() const noexcept {
  if (theta_e_mirrored_) return;
  theta_e_.triangularView<Eigen::StrictlyUpper>() = theta_e_.transpose();
  theta_e_mirrored_ = true;
}

void ExcitationMemory::assembleLower() const noexcept {
  if (!theta_stale_) return;
  // Θ_k = (S + E) + C, lower triangle, column by column (contiguous).
  for (int j = 0; j < N_; ++j) {
    const int m = N_ - j;
    theta_.col(j).tail(m) = SE_.col(j).tail(m) + C_.col(j).tail(m);  // = (S + E) + C
  }
  theta_stale_ = false;
}

void ExcitationMemory::assembleTheta() const noexcept {
  assembleLower();
  if (!upper_stale_) return;
  theta_.triangularView<Eigen::StrictlyUpper>() = theta_.transpose();
  upper_stale_ = false;
}

void ExcitationMemory::leastSquaresEstimate(Eigen::Ref<VectorX> out, double reg) const {
  if (out.size() != N_)
    throw std::invalid_argument("leastSquaresEstimate: out has size " + std::to_string(out.size()) +
                                ", expected " + std::to_string(N_));
  const MatrixX A = thetaE() + reg * MatrixX::Identity(N_, N_);
  out = A.ldlt().solve(n_e_);
}

std::size_t ExcitationMemory::memoryBytes() const noexcept {
  const auto bytes = [](const auto& m) { return sizeof(double) * static_cast<std::size_t>(m.size()); };
  return sizeof(*this) - sizeof(tracker_) + tracker_.memoryBytes() + bytes(ring_) + bytes(C_) + bytes(c_) +
         bytes(S_) + bytes(E_) + bytes(SE_) + bytes(s_) + bytes(e_) + bytes(se_) + bytes(theta_) + bytes(nvec_) + bytes(theta_e_) +
         bytes(n_e_) + bytes(cand_) + bytes(cand_n_) - sizeof(fit_chol_) + fit_chol_.memoryBytes() +
         bytes(w_e_) + bytes(fit_n_) + bytes(r_) + bytes(phi_s_) + bytes(tau_s_);
}

}  // namespace rclrc
