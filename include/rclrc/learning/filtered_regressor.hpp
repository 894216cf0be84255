#pragma once
// Filtered regressors Φ_f (n × N) and filtered torques τ_f with Φ_f W = τ_f, W = [W_base; f_v; f_c; f_o].
//
// Acceleration-free (RCLRC, NOTES §5, paper eqs. (20)–(26) with errata E1, E2, E8), at step k:
//   τ_f,k   = β τ_f,k-1 + (1-β) τ_k-1                               (τ_f,0 = 0)
//   X_k     = β X_k-1   + (1-β) (−α_d Φ1_k-1 − Φ̄2 + Φ̄G) P_m          (X_0 = −α_d Φ1_0 P_m)
//   Xfr_k   = β Xfr_k-1 + (1-β) Φ̄fric                                (Xfr_0 = 0)
//   Φ_f,k   = [α_d Φ1_k P_m + X_k,  Xfr_k]
// with trapezoid averages Φ̄ = ½(Φ_k-1 + Φ_k) over the period just measured (causal), β = e^{-αT},
// α_d = (1-β)/T. The projection onto base parameters is applied before filtering (n × m, not n × 10n).
//
// DDF baseline (CLRC): q̈̂ = λ_d s/(s+λ_d)[q̇] and Φ_f = L[[Φ(q, q̇, q̇, q̈̂) P_m, Φ_fric]] (ZOH, like τ).
#include "rclrc/learning/filters.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/regressors/regressors.hpp"

namespace rclrc {

/// Common interface: call update(q_k, q̇_k, τ_k-1) once per control period; then phiF() and tauF() hold the
/// aligned pair at step k. The first call initializes (τ_k-1 is ignored). All real-time: noexcept, no allocation.
class FilteredRegressorBase {
 public:
  virtual ~FilteredRegressorBase() = default;
  virtual void update(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                      const Eigen::Ref<const VectorX>& tau_prev) noexcept = 0;
  const MatrixX& phiF() const noexcept { return phi_f_; }  ///< Φ_f,k (n × N)
  const VectorX& tauF() const noexcept { return tau_f_; }  ///< τ_f,k (n)
  bool initialized() const noexcept { return initialized_; }
  virtual void reset() noexcept { initialized_ = false; }

 protected:
  FilteredRegressorBase(const Model& model, const BaseParameters& bp, double alpha, double dt);
  const Model& model_;
  const BaseParameters& bp_;
  LowPassFilter lpf_;
  int n_, m_, N_;
  RegressorData rd_;
  MatrixX phi_f_;
  VectorX tau_f_;
  bool initialized_ = false;
};

/// The acceleration-free filtered regressor of RCLRC.
class AccelerationFreeFilteredRegressor final : public FilteredRegressorBase {
 public:
  AccelerationFreeFilteredRegressor(const Model& model, const BaseParameters& bp, double alpha, double dt);
  void update(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
              const Eigen::Ref<const VectorX>& tau_prev) noexcept override;

 private:
  MatrixX X_, Xfr_;                   // filter states (n × m, n × 3n)
  MatrixX P1_, P2_, PG_, Pfr_;        // Φ1_k P_m, Φ2_k P_m, Φ_G,k P_m, Φ_fric,k
  MatrixX P1_prev_, P2_prev_, PG_prev_, Pfr_prev_;
  MatrixX drive_;                     // n × m scratch
};

/// The DDF-based filtered regressor of the CLRC baseline (uses an estimated acceleration).
class DdfFilteredRegressor final : public FilteredRegressorBase {
 public:
  DdfFilteredRegressor(const Model& model, const BaseParameters& bp, double alpha, double lambda_d, double dt);
  void update(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
              const Eigen::Ref<const VectorX>& tau_prev) noexcept override;
  const VectorX& accelerationEstimate() const noexcept { return qdd_hat_; }

 private:
  DirtyDerivativeFilter ddf_;
  VectorX qdd_hat_;
  MatrixX phi_prev_;  // [Φ(q, q̇, q̇, q̈̂) P_m, Φ_fric] at k-1 (n × N)
};

}  // namespace rclrc
