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
// Irregular sampling (logs): update(..., Δt) runs the same recursions over a step Δt_k with β_k = e^{-αΔt_k},
// exact under the same holds. The momentum part is the filtered difference quotient of p = Φ1 P_m W,
// y_k+1 = β_k y_k + α_d,k (p_k+1 − p_k) with α_d,k = (1−β_k)/Δt_k; it is kept as y_k = a_k Φ1_k P_m + X_k, and
// when α_d changes from a to a' the state is re-expressed, X ← X + β_k (a − a') Φ1_k P_m (zero for a uniform
// log, which then gives the uniform filter bit for bit).
//
// DDF baseline (CLRC): q̈̂ = λ_d s/(s+λ_d)[q̇] and Φ_f = L[[Φ(q, q̇, q̇, q̈̂) P_m, Φ_fric]] (ZOH, like τ).
#include <memory>

#include "rclrc/learning/filters.hpp"
#include "rclrc/learning/noise_compensation.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/regressors/regressors.hpp"

namespace rclrc {

/// Common interface: call update(q_k, q̇_k, τ_k-1) once per control period; then phiF() and tauF() hold the
/// aligned pair at step k. The first call initializes (τ_k-1 is ignored). All real-time: noexcept, no allocation.
class FilteredRegressorBase {
 public:
  virtual ~FilteredRegressorBase() = default;
  void update(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
              const Eigen::Ref<const VectorX>& tau_prev) noexcept {
    update(q, qd, tau_prev, lpf_.dt());
  }
  /// The same after a step of `step` seconds (> 0, finite) since the previous call (irregular logs); τ_k-1 is
  /// the torque over that step.
  void update(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
              const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept {
    prepare(q, qd, tau_prev, step);
    commit();
  }
  /// Compute, then commit (the controller's step checks the candidate before anything changes, issue #13):
  /// prepare() computes Φ_f,k and τ_f,k into candidatePhiF()/candidateTauF() and changes no state; commit()
  /// makes the prepared sample the filter's state (buffer swaps, no copy). update() is prepare() + commit(),
  /// bit for bit. A prepare() not followed by commit() is forgotten by the next prepare().
  virtual void prepare(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                       const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept = 0;
  virtual void commit() noexcept = 0;
  /// One forward pass per control step (issue #12): a filter built on Φ1, Φ2, Φ_G and Φ_fric of (q_k, q̇_k) offers
  /// their buffer here, for a caller that computes them in its own pass (controlAndMomentumRegressors, beside the
  /// control regressor); nullptr if the filter does not take them. prepareGiven() is then prepare() without the
  /// filter's own pass, bit for bit, on the buffer as the caller filled it for this (q, q̇).
  virtual BaseMomentumRegressors* momentumInput() noexcept { return nullptr; }
  /// The same for a filter built on the control regressor of (q_k, q̇_k) (the DDF baseline): the buffer of its n
  /// joint transforms, for a caller whose own pass over q_k computed them (controlProducts); nullptr if the filter
  /// takes none. prepareGiven() then starts from the transforms as the caller copied them for this q.
  virtual std::vector<Transform>* transformsInput() noexcept { return nullptr; }
  virtual void prepareGiven(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                            const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept {
    prepare(q, qd, tau_prev, step);
  }
  const MatrixX& phiF() const noexcept { return phi_f_; }  ///< Φ_f,k (n × N)
  const VectorX& tauF() const noexcept { return tau_f_; }  ///< τ_f,k (n)
  const MatrixX& candidatePhiF() const noexcept { return phi_next_; }  ///< Φ_f of the prepared sample
  const VectorX& candidateTauF() const noexcept { return tau_next_; }  ///< τ_f of the prepared sample
  bool initialized() const noexcept { return initialized_; }
  virtual void reset() noexcept { initialized_ = false; }
  /// Hands the filter the q̇-noise compensation (nullptr: none; not owned, must outlive the filter). Returns true
  /// if the filter evaluates it in prepare() (then c->lastRows() belongs to the prepared sample) and applies its
  /// first-moment correction; false if it has no use for it (the caller evaluates it for the memory).
  virtual bool setNoiseCompensation(QdNoiseCompensation* c) noexcept {
    (void)c;
    return false;
  }

 protected:
  FilteredRegressorBase(const Model& model, const BaseParameters& bp, double alpha, double dt);
  const Model& model_;
  const BaseParameters& bp_;
  LowPassFilter lpf_;
  int n_, m_, N_;
  RegressorData rd_;
  MatrixX phi_f_, phi_next_;
  VectorX tau_f_, tau_next_;
  bool initialized_ = false;
  void commitBase() noexcept {  // the outputs of the prepared sample become the state
    phi_f_.swap(phi_next_);
    tau_f_.swap(tau_next_);
    initialized_ = true;
  }
  /// out = state + g (input − state): LowPassFilter::blend into another buffer, with the same rounding.
  template <class O, class S, class U>
  static void blendInto(Eigen::MatrixBase<O>& out, const Eigen::MatrixBase<S>& state,
                        const Eigen::MatrixBase<U>& input, double g) noexcept {
    out = state + g * (input - state);
  }
};

/// The acceleration-free filtered regressor of RCLRC.
class AccelerationFreeFilteredRegressor final : public FilteredRegressorBase {
 public:
  AccelerationFreeFilteredRegressor(const Model& model, const BaseParameters& bp, double alpha, double dt);
  void prepare(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
               const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept override;
  BaseMomentumRegressors* momentumInput() noexcept override { return &cur_; }
  void prepareGiven(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                    const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept override;
  void commit() noexcept override;
  void reset() noexcept override;
  /// Evaluates c at every prepared sample (its k: the samples committed since reset) and subtracts its Φ2 noise
  /// mean from the Φ2 input.
  bool setNoiseCompensation(QdNoiseCompensation* c) noexcept override {
    noise_ = c;
    return c != nullptr;
  }

 private:
  QdNoiseCompensation* noise_ = nullptr;
  std::int64_t samples_ = 0;          // committed since reset (the compensation's k)
  MatrixX X_, Xfr_;                   // filter states (n × m, n × 3n)
  MatrixX X_next_, Xfr_next_;         // their values after the prepared sample
  double a_next_ = 0.0;
  BaseMomentumRegressors cur_, prev_;  // Φ1 P_m, Φ2 P_m, Φ_G P_m, Φ_fric at k and k − 1
  double a_rep_ = 0.0;                // the α_d of the representation Φ_f = a Φ1 P_m + X
};

/// The DDF-based filtered regressor of the CLRC baseline (uses an estimated acceleration).
class DdfFilteredRegressor final : public FilteredRegressorBase {
 public:
  DdfFilteredRegressor(const Model& model, const BaseParameters& bp, double alpha, double lambda_d, double dt);
  void prepare(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
               const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept override;
  std::vector<Transform>* transformsInput() noexcept override { return &rd_.X_up; }
  void prepareGiven(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                    const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept override;
  void commit() noexcept override;
  const VectorX& accelerationEstimate() const noexcept { return qdd_hat_; }

 private:
  void prepareWith(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                   const Eigen::Ref<const VectorX>& tau_prev, double step, bool transforms_given) noexcept;
  DirtyDerivativeFilter ddf_, ddf_next_;
  VectorX qdd_hat_, qdd_next_;
  VectorX qd_prev_, qd_next_;  // q̇_k-1: the DDF state advances over a step once its length is known
  MatrixX phi_prev_, phi_prev_next_;  // [Φ(q, q̇, q̇, q̈̂) P_m, Φ_fric] at k-1 (n × N)
};

/// Relative degree 2 (issue #10, noise): Φ_f = L[Φ_f⁽¹⁾], τ_f = L[τ_f⁽¹⁾] — a second first-order stage over any
/// filtered regressor (its own lpf, the same α). Since L is linear, Φ_f⁽¹⁾W = τ_f⁽¹⁾ gives Φ_f W = τ_f exactly, and
/// the acceleration-free regressor then has the continuous form L²[ṗ] = α(L[p] − L²[p]) (s L² = α(L − L²)): the
/// raw q̇ of the current sample enters with weight α_d (1−β) ≈ α²T instead of α_d ≈ α, which removes most of the
/// errors-in-variables bias of q̇ noise in Θ (docs/robustness.md). The price: more lag, a smaller λ_min(Θ).
class SecondOrderFilteredRegressor final : public FilteredRegressorBase {
 public:
  /// Takes ownership of the first stage, which must have been built with the same model, bp, alpha and dt.
  SecondOrderFilteredRegressor(std::unique_ptr<FilteredRegressorBase> first, const Model& model,
                               const BaseParameters& bp, double alpha, double dt);
  void prepare(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
               const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept override;
  BaseMomentumRegressors* momentumInput() noexcept override { return first_->momentumInput(); }
  std::vector<Transform>* transformsInput() noexcept override { return first_->transformsInput(); }
  void prepareGiven(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                    const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept override;
  void commit() noexcept override;
  void reset() noexcept override;
  bool setNoiseCompensation(QdNoiseCompensation* c) noexcept override { return first_->setNoiseCompensation(c); }
  const FilteredRegressorBase& firstStage() const noexcept { return *first_; }

 private:
  std::unique_ptr<FilteredRegressorBase> first_;
  void blendFirst(double step) noexcept;  // this stage over the first stage's prepared sample
};

}  // namespace rclrc
