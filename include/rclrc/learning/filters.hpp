#pragma once
// Discrete first-order filters for the learning layer, exact under zero-order hold (NOTES §5).
// Both are real-time: update/estimate are noexcept, work in place and never allocate.
#include <Eigen/Core>
#include <cassert>
#include <cmath>

#include "rclrc/spatial/spatial.hpp"

namespace rclrc {

/// L(s) = α/(s+α) sampled with period T under zero-order hold (input constant over each period):
/// x_{k+1} = β x_k + (1-β) u_k with β = e^{-αT}. This is the exact sampled solution of ẋ = α(u - x), so the
/// filter adds no discretization error for piecewise-constant inputs (e.g. the applied torque).
/// α_d = (1-β)/T (NOTES §5) is the rate that makes the discrete filtered-regressor identity exact (E8).
class LowPassFilter {
 public:
  /// alpha > 0 (rad/s), dt > 0 (s); throws std::invalid_argument otherwise.
  LowPassFilter(double alpha, double dt);

  double alpha() const noexcept { return alpha_; }
  double dt() const noexcept { return dt_; }
  /// β = e^{-αT}.
  double beta() const noexcept { return beta_; }
  /// 1 - β, computed as -expm1(-αT) (no cancellation for small αT).
  double gain() const noexcept { return gain_; }
  /// α_d = (1-β)/T (4.98752 for α = 5, T = 1 ms).
  double alphaDiscrete() const noexcept { return gain_ / dt_; }

  /// state ← β state + (1-β) input, coefficient-wise, for any Eigen vector or matrix of equal size.
  /// Evaluated as state += (1-β)(input - state): the rounding error shrinks with input - state, and a state
  /// equal to a constant input stays exactly constant. No temporaries; state may be a block (an lvalue or a
  /// temporary block expression).
  template <class S, class U>
  void update(Eigen::MatrixBase<S>& state, const Eigen::MatrixBase<U>& input) const noexcept {
    blend(state, input, gain_);
  }
  template <class S, class U>
  void update(Eigen::MatrixBase<S>&& state, const Eigen::MatrixBase<U>& input) const noexcept {
    blend(state, input, gain_);
  }

  /// 1 - e^{-α Δt} for a step Δt other than the nominal one (irregular logs); gain() when Δt == dt().
  double gainFor(double step) const noexcept { return step == dt_ ? gain_ : -std::expm1(-alpha_ * step); }
  /// state ← state + g (input - state): the ZOH update over a step whose gain g = gainFor(Δt).
  template <class S, class U>
  static void blend(Eigen::MatrixBase<S>& state, const Eigen::MatrixBase<U>& input, double g) noexcept {
    assert(state.rows() == input.rows() && state.cols() == input.cols());
    state += g * (input - state);
  }

 private:
  double alpha_;
  double dt_;
  double beta_;
  double gain_;
};

/// Dirty-derivative filter q̈̂ = λ_d s/(s+λ_d)[q̇] (baseline CLRC, NOTES §5), exact under zero-order hold:
/// z_{k+1} = e^{-λ_d T} z_k + (1 - e^{-λ_d T}) q̇_k,  q̈̂_k = λ_d (q̇_k - z_k).
/// z = λ_d/(s+λ_d)[q̇] is the owned state (n). Per step: estimate(q̇_k, out), then update(q̇_k).
class DirtyDerivativeFilter {
 public:
  /// lambda_d > 0 (rad/s), dt > 0 (s), n ≥ 1 joints; throws std::invalid_argument otherwise.
  /// The state starts at zero; call reset(q̇_0) to start without a transient.
  DirtyDerivativeFilter(double lambda_d, double dt, int n);

  double lambda() const noexcept { return lambda_; }
  double dt() const noexcept { return lpf_.dt(); }
  double beta() const noexcept { return lpf_.beta(); }
  int size() const noexcept { return static_cast<int>(z_.size()); }

  /// out = λ_d (q̇_k - z_k) (n); does not change the state.
  void estimate(const Eigen::Ref<const VectorX>& qd, Eigen::Ref<VectorX> out) const noexcept;
  /// z ← e^{-λ_d T} z + (1 - e^{-λ_d T}) q̇_k.
  void update(const Eigen::Ref<const VectorX>& qd) noexcept;
  /// The same over a step Δt (> 0) other than T (irregular logs): z ← e^{-λ_d Δt} z + (1 - e^{-λ_d Δt}) q̇_k.
  void update(const Eigen::Ref<const VectorX>& qd, double step) noexcept;
  /// z ← q̇_0, so that the first estimate is zero.
  void reset(const Eigen::Ref<const VectorX>& qd0) noexcept;

  /// The filter state z (n), for snapshots.
  const VectorX& state() const noexcept { return z_; }
  /// Restore a snapshot taken with state() (size n).
  void setState(const Eigen::Ref<const VectorX>& z) noexcept;

 private:
  double lambda_;
  LowPassFilter lpf_;
  VectorX z_;
};

}  // namespace rclrc
