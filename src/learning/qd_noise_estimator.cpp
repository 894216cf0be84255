#include "rclrc/learning/qd_noise_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rclrc {

QdNoiseEstimator::QdNoiseEstimator(int n, double dt, double time_constant) : n_(n) {
  if (n < 1) throw std::invalid_argument("QdNoiseEstimator: n must be >= 1, got " + std::to_string(n));
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("QdNoiseEstimator: dt must be > 0");
  if (!(time_constant >= dt) || !std::isfinite(time_constant))
    throw std::invalid_argument("QdNoiseEstimator: time_constant must be >= dt and finite");
  rate_ = dt / time_constant;
  qd1_ = qd2_ = mean_ = sigma_ = VectorX::Zero(n);
  qd1_next_ = qd2_next_ = mean_next_ = sigma_next_ = VectorX::Zero(n);
}

void QdNoiseEstimator::prepare(const Eigen::Ref<const VectorX>& qd) noexcept {
  static const double kScale = std::sqrt(M_PI / 12.0);  // σ = √(π/12) E|d|, d ~ N(0, 6σ²)
  count_next_ = count_ + 1;
  qd2_next_ = qd1_;
  qd1_next_ = qd;
  if (count_ < 2) {  // no second difference yet
    mean_next_ = mean_;
    sigma_next_ = sigma_;
    return;
  }
  const long m = count_ - 1;  // second differences so far, this one included
  // Running average while m·rate < 1 (the first τ_σ), then the exponential average of rate dt/τ_σ.
  const double w = std::max(1.0 / static_cast<double>(m), rate_);
  for (int j = 0; j < n_; ++j) {
    const double d = std::abs(qd[j] - 2.0 * qd1_[j] + qd2_[j]);
    mean_next_[j] = mean_[j] + w * (d - mean_[j]);
    sigma_next_[j] = kScale * mean_next_[j];
  }
}

void QdNoiseEstimator::commit() noexcept {
  count_ = count_next_;
  qd1_.swap(qd1_next_);
  qd2_.swap(qd2_next_);
  mean_.swap(mean_next_);
  sigma_.swap(sigma_next_);
}

void QdNoiseEstimator::reset() noexcept {
  count_ = count_next_ = 0;
  qd1_.setZero();
  qd2_.setZero();
  mean_.setZero();
  sigma_.setZero();
  mean_next_.setZero();
  sigma_next_.setZero();
}

}  // namespace rclrc
