// Zero-order-hold first-order filters (NOTES §5).
#include "rclrc/learning/filters.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rclrc {

namespace {

void requirePositive(double value, const char* what) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(what) + " must be positive and finite, got " +
                                std::to_string(value));
}

}  // namespace

LowPassFilter::LowPassFilter(double alpha, double dt) : alpha_(alpha), dt_(dt), beta_(0.0), gain_(0.0) {
  requirePositive(alpha, "LowPassFilter: alpha");
  requirePositive(dt, "LowPassFilter: dt");
  beta_ = std::exp(-alpha * dt);
  gain_ = -std::expm1(-alpha * dt);
}

DirtyDerivativeFilter::DirtyDerivativeFilter(double lambda_d, double dt, int n)
    : lambda_(lambda_d), lpf_(lambda_d, dt), z_(VectorX::Zero(n > 0 ? n : 0)) {
  if (n < 1) throw std::invalid_argument("DirtyDerivativeFilter: n must be >= 1, got " + std::to_string(n));
}

void DirtyDerivativeFilter::estimate(const Eigen::Ref<const VectorX>& qd,
                                     Eigen::Ref<VectorX> out) const noexcept {
  assert(qd.size() == z_.size() && out.size() == z_.size());
  out = lambda_ * (qd - z_);
}

void DirtyDerivativeFilter::update(const Eigen::Ref<const VectorX>& qd) noexcept {
  assert(qd.size() == z_.size());
  lpf_.update(z_, qd);
}

void DirtyDerivativeFilter::update(const Eigen::Ref<const VectorX>& qd, double step) noexcept {
  assert(qd.size() == z_.size());
  LowPassFilter::blend(z_, qd, lpf_.gainFor(step));
}

void DirtyDerivativeFilter::reset(const Eigen::Ref<const VectorX>& qd0) noexcept {
  assert(qd0.size() == z_.size());
  z_ = qd0;
}

void DirtyDerivativeFilter::setState(const Eigen::Ref<const VectorX>& z) noexcept {
  assert(z.size() == z_.size());
  z_ = z;
}

}  // namespace rclrc
