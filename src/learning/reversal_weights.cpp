#include "rclrc/learning/reversal_weights.hpp"

#include <cmath>
#include <stdexcept>

namespace rclrc {

ReversalWeights::ReversalWeights(double alpha, double dt, int order, double speed, double power, int n)
    : lpf_(alpha, dt), order_(order), v0_(speed), p_(power) {
  if (order != 1 && order != 2) throw std::invalid_argument("ReversalWeights: order must be 1 or 2");
  if (!std::isfinite(speed) || !(speed > 0.0))
    throw std::invalid_argument("ReversalWeights: speed must be a finite number > 0");
  if (!std::isfinite(power) || !(power > 0.0))
    throw std::invalid_argument("ReversalWeights: power must be a finite number > 0");
  if (n < 1) throw std::invalid_argument("ReversalWeights: n must be >= 1");
  z_ = z_next_ = MatrixX::Zero(n, order);
  root_w_ = VectorX::Ones(n);
}

template <class Speed>
void ReversalWeights::prepareWith(const Eigen::Ref<const VectorX>& qd, double step, Speed speed) noexcept {
  const double g = lpf_.gainFor(step);
  bool unit = true;
  for (Eigen::Index j = 0; j < z_.rows(); ++j) {
    const double v0 = speed(j);
    double u;  // the indicator of a reversal, in [0, 1]
    if (v0 > 0.0) {
      const double v = qd[j] / v0;  // |v| = ∞ for a tiny v_0: u = 0
      // exp(−x) is 0 in double for x ≥ 746; skipping it there avoids libm's underflow path (errno) at
      // every step where v_0 ≪ |q̇| (auto on noise-free data) and gives the same bits.
      u = v * v >= 746.0 ? 0.0 : std::exp(-v * v);
    } else {
      u = qd[j] == 0.0 ? 1.0 : 0.0;  // the limit v_0 → 0
    }
    for (int s = 0; s < order_; ++s) {
      // Each stage as the learning filter's (ZOH blend); stage s + 1 takes stage s's new value, as L² does.
      const double x = started_ ? z_(j, s) + g * (u - z_(j, s)) : u;
      z_next_(j, s) = x;
      u = x;
    }
    const double rest = 1.0 - u;  // u ∈ [0, 1]: a convex blend of values in [0, 1]
    // pow(1, y) = 1 exactly: far from every reversal (most steps) the weight needs no pow.
    root_w_[j] = rest == 1.0 ? 1.0 : (rest > 0.0 ? std::pow(rest, 0.5 * p_) : 0.0);
    unit = unit && root_w_[j] == 1.0;
  }
  unit_ = unit;
}

void ReversalWeights::prepare(const Eigen::Ref<const VectorX>& qd, double step) noexcept {
  prepareWith(qd, step, [this](Eigen::Index) { return v0_; });
}

void ReversalWeights::prepare(const Eigen::Ref<const VectorX>& qd, double step,
                              const Eigen::Ref<const VectorX>& speed) noexcept {
  prepareWith(qd, step, [&speed](Eigen::Index j) { return speed[j]; });
}

void ReversalWeights::commit() noexcept {
  z_ = z_next_;
  started_ = true;
}

void ReversalWeights::reset() noexcept {
  started_ = false;
  z_.setZero();
  z_next_.setZero();
  root_w_.setOnes();
  unit_ = true;
}

}  // namespace rclrc
