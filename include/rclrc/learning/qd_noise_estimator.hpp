#pragma once
// Online estimate of the q̇ measurement noise σ_v,j (docs/notation.md), for `tracking_qd_noise: auto`.
//
// The second difference of the measured q̇, d_k = q̇_k − 2 q̇_{k−1} + q̇_{k−2}, is T² q⃛ plus (ν_k − 2ν_{k−1} +
// ν_{k−2}), which for white ν of deviation σ is Gaussian with variance 6σ²; at 1 kHz the signal's part T² q⃛ is
// 1e-6 of the jerk, far below any noise that matters. So σ̂ = √(π/12) · mean |d| (E|d| = √(6σ²)·√(2/π)); the
// mean absolute value rather than the mean square, so that a rare large d (an impact) weighs linearly. The mean
// is the running average over the first τ_σ seconds, then an exponential average with that time constant
// (estimateQdNoise does the same offline with the median of a log). Real-time: prepare/commit noexcept, no
// allocation; prepare leaves the committed state alone (a rejected step changes nothing).
#include <Eigen/Core>

#include "rclrc/spatial/spatial.hpp"

namespace rclrc {

class QdNoiseEstimator {
 public:
  /// n ≥ 1 joints; dt > 0 the sample period; time_constant τ_σ ≥ dt [s]. Throws std::invalid_argument.
  QdNoiseEstimator(int n, double dt, double time_constant = 10.0);
  /// The candidate estimate after the sample q̇ (n). σ̂ stays 0 until the third sample (the first d).
  void prepare(const Eigen::Ref<const VectorX>& qd) noexcept;
  /// σ̂ of the prepared sample (n).
  const VectorX& candidateSigma() const noexcept { return sigma_next_; }
  /// σ̂ of the committed state (n).
  const VectorX& sigma() const noexcept { return sigma_; }
  void commit() noexcept;
  /// Back to no history (σ̂ = 0).
  void reset() noexcept;

 private:
  int n_;
  double rate_;  // dt / τ_σ
  long count_ = 0, count_next_ = 0;  // samples taken
  VectorX qd1_, qd2_, mean_, sigma_;  // q̇_{k−1}, q̇_{k−2}, mean |d|, σ̂ (committed)
  VectorX qd1_next_, qd2_next_, mean_next_, sigma_next_;
};

}  // namespace rclrc
