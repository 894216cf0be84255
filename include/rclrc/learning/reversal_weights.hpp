#pragma once
// Row weights of the learning data near velocity reversals (docs/robustness.md, "q̇ noise").
//
// Row j of a filtered sample (Φ_f, τ_f) is joint j's filtered torque balance. Its Coulomb entry L^r[s(q̇_j)]
// is the part that q̇ noise corrupts most: where |q̇_j| is within a few noise deviations of zero, the shape
// s(q̇/ε) of the measured q̇ is close to a coin toss (docs/robustness.md measures this channel's share of the
// error). The weight of row j is
//   w_j = (1 − z_j)^p,   z_j = L^r[exp(−(q̇_j / v_0)²)],
// with L^r the learning filter itself (same α and order), so that z_j ∈ [0, 1] is the share of the row's
// filtered content that came from samples near a reversal of joint j. The memory takes D^½ Φ_f and D^½ τ_f,
// D = diag(w): Θ = Σ T Φ_fᵀ D Φ_f, N = Σ T Φ_fᵀ D τ_f (weighted least squares). Φ_f W = τ_f holds row by row,
// so D^½ Φ_f W = D^½ τ_f holds too: Θ stays positive semidefinite, N_e − Θ_e W is the weighted residual, and
// the law and its stability argument are those of unweighted data. The weights change how much each sample
// counts, not what it says; they cost λ_min(Θ), so the data term converges more slowly (README: with κ = 3).
//
// Real-time: prepare/commit are noexcept and never allocate; prepare leaves the committed state alone
// (a rejected step changes nothing).
#include <Eigen/Core>
#include "rclrc/learning/filters.hpp"
#include "rclrc/spatial/spatial.hpp"

namespace rclrc {

class ReversalWeights {
 public:
  /// alpha, dt: the learning filter's; order 1 or 2 (its relative degree); speed v_0 > 0 [rad/s or m/s];
  /// power p > 0; n ≥ 1 joints. Throws std::invalid_argument otherwise.
  ReversalWeights(double alpha, double dt, int order, double speed, double power, int n);

  /// The candidate state after the sample q̇ (n) over a step of length `step` (> 0), and its √w_j. The
  /// committed state is unchanged. The first sample after construction or reset() starts every stage at its
  /// own indicator (no history).
  void prepare(const Eigen::Ref<const VectorX>& qd, double step) noexcept;
  /// The same with a speed v_0,j per joint (n, ≥ 0; `reversal_weight_speed: auto` passes k σ̂_j) instead of
  /// the constructor's: v_0,j = 0 takes the indicator as 1 at q̇_j = 0 exactly and 0 elsewhere.
  void prepare(const Eigen::Ref<const VectorX>& qd, double step,
               const Eigen::Ref<const VectorX>& speed) noexcept;
  /// √w_j of the prepared sample (n). The controller does not copy the rows: it passes these to
  /// ExcitationMemory::push, which weights them inside its rank update.
  const VectorX& rootWeights() const noexcept { return root_w_; }
  /// Every √w_j of the prepared sample is exactly 1 (far from every reversal): weighting would multiply by 1,
  /// so the controller pushes the rows unweighted, the same bits without the scaling's work.
  bool unit() const noexcept { return unit_; }
  /// The filtered indicator z_j of the last filter stage, committed state (n).
  Eigen::Ref<const VectorX> share() const noexcept { return z_.col(order_ - 1); }
  /// Adopt the prepared state.
  void commit() noexcept;
  /// Back to no history.
  void reset() noexcept;

  double speed() const noexcept { return v0_; }
  double power() const noexcept { return p_; }
  int order() const noexcept { return order_; }

 private:
  LowPassFilter lpf_;
  int order_;
  double v0_, p_;
  bool started_ = false;
  bool unit_ = true;
  template <class Speed>
  void prepareWith(const Eigen::Ref<const VectorX>& qd, double step, Speed speed) noexcept;
  MatrixX z_, z_next_;  // n × order: the stages' states
  VectorX root_w_;
};

}  // namespace rclrc
