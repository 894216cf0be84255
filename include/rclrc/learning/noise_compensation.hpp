#pragma once
// Errors-in-variables bias compensation of the excitation matrix for white q̇ noise (issue #10, remedy 2;
// docs/robustness.md, docs/notation.md "q̇ noise").
//
// With a measured q̇_m = q̇ + ν, ν white with standard deviation σ_j on joint j, Φ_f gains the zero-mean part
//   Φ_f^ν,k = Σ_j Σ_i ν_j,k-i (c1_i a_j(q_k-i) + cv_i f_j),   a_j(q) = [Φ1(q, e_j) P_m, 0],  f_j = e_j e_{m+j}ᵀ,
// through the two channels in which the filtered regressor is linear in q̇: the momentum Φ1(q, q̇) (impulse
// response c1 from the Φ1 input to Φ_f) and the viscous column (cv). So E[Φ_fᵀΦ_f] exceeds the noise-free value by
//   B_k = Σ_j σ_j² Σ_i (c1_i a_j + cv_i f_j)ᵀ(c1_i a_j + cv_i f_j)
//       ≈ Σ_j σ_j² [s11 a_jᵀa_j + s12 (a_jᵀf_j + f_jᵀa_j) + s22 f_jᵀf_j],   s11 = Σ c1², s12 = Σ c1 cv, s22 = Σ cv²,
// the approximation taking a_j at q_k for the few 1/α the impulse response lasts (an error of the order of a
// filter delay over the window, ~0.3 % of B for α = 10, τ_d = 30 s). Θ − Σ T B_k is then unbiased to that order.
// Φ2 (quadratic in q̇) has a noise mean, Σ_j σ_j² Φ2(q, e_j): phi2Mean(), which the acceleration-free filter
// subtracts from its input (a first-moment correction of Φ_f itself). Neglected: the variance of Φ2's noise (it
// enters through L only, ~1/α of the Φ1 channel's amplitude), the
// Coulomb columns' mean bias E[s(q̇ + ν)] ≠ s(q̇) (a nonlinearity, not a variance: its first-order correction
// s − (σ²/2)s'' was measured and dropped, docs/robustness.md), and, in closed loop, the
// correlation of ν with the applied torque through the feedback (τ_f is a one-step-delayed L of τ, so the cross
// sum Σ c1_i d_i is O(αT) smaller than s11; gains().cross gives it).
//
// Cost: B_k is built for one joint per push, j = k mod n, weighted by n (unbiased; the sum over any n
// consecutive pushes is the full B to the same order): one momentum regressor and an (n+1)-row rank update.
#include <cstdint>
#include <memory>

#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/regressors/regressors.hpp"

namespace rclrc {

/// The filters whose noise channels are known (FilteredRegressorBase's implementations).
enum class NoiseFilterKind {
  AccelerationFree,  ///< RCLRC's Φ_f = α_d Φ1 − L[α_d Φ1 ...] (Φ1 channel α_d (1 − L), viscous channel L)
  Ddf,               ///< CLRC's Φ_f = L[Φ(q, q̇, q̇, q̈̂)], q̈̂ = λ_d (1 − L_λd)[q̇] (Φ1 = the acceleration channel)
};

/// Sums of the channels' impulse responses (sampled at T, the filters' exact discrete recursions, order 1 or 2
/// first-order stages at α): s11 = Σ c1_i², s12 = Σ c1_i cv_i, s22 = Σ cv_i², and cross = Σ c1_i d_i with d the
/// response of τ_f to the torque of the same step's measurement.
struct NoiseChannelGains {
  double s11 = 0.0, s12 = 0.0, s22 = 0.0, cross = 0.0;
};
/// Throws std::invalid_argument for order ∉ {1, 2} or a non-positive α, λ_d or T.
NoiseChannelGains noiseChannelGains(NoiseFilterKind kind, int order, double alpha, double lambda_d, double dt);

/// The per-push estimate of the noise part of Φ_fᵀΦ_f as a Gram matrix ZᵀZ (Z: (n+1) × N), for
/// ExcitationMemory::push(Φ_f, τ_f, accept, Z). Real-time after construction: noexcept, no allocation.
class QdNoiseCompensation {
 public:
  /// sigma: q̇ noise standard deviation per joint (n, finite, ≥ 0); N = bp.m + 3n.
  QdNoiseCompensation(const Model& model, const BaseParameters& bp, const VectorX& sigma,
                      const NoiseChannelGains& gains);
  /// Evaluates the corrections of sample k (0, 1, ...) at joint angles q, for joint j = k mod n: the rows Z
  /// (E[ZᵀZ] over k mod n is B(q) of the header) and the mean of Φ2's noise. No other state: the result depends on
  /// (q, k) only.
  void evaluate(const Eigen::Ref<const VectorX>& q, std::int64_t k) noexcept;
  /// Z of the last evaluate() ((n+1) × N).
  const MatrixX& lastRows() const noexcept { return Z_; }
  /// evaluate(q, k), then lastRows().
  const MatrixX& rows(const Eigen::Ref<const VectorX>& q, std::int64_t k) noexcept {
    evaluate(q, k);
    return Z_;
  }
  /// First moment of Φ2's noise, of the last evaluate() (n × m, projected): Φ2 is quadratic in q̇, so
  /// E[Φ2(q, q̇ + ν)] = Φ2(q, q̇) + Σ_j σ_j² Φ2(q, e_j); this is n σ_j² Φ2(q, e_j) P_m for the evaluated joint
  /// (unbiased over k mod n). The acceleration-free filter subtracts it from its Φ2 input.
  const MatrixX& phi2Mean() const noexcept { return D2_; }
  /// B(q) in full (N × N, all joints): the expectation of rows(q, k)ᵀrows(q, k) over k mod n. Allocates; for
  /// tests and diagnostics.
  MatrixX bias(const Eigen::Ref<const VectorX>& q);
  const NoiseChannelGains& gains() const noexcept { return g_; }
  const VectorX& sigma() const noexcept { return sigma_; }

 private:
  // Z and D2 for joint j: Z scaled by `scale`, D2 by scale²
  void fillJoint(const Eigen::Ref<const VectorX>& q, int j, double scale) noexcept;
  const Model& model_;
  const BaseParameters& bp_;
  VectorX sigma_, e_;
  NoiseChannelGains g_;
  double r11_ = 0.0, r12_ = 0.0, r22_ = 0.0;  // [[s11, s12], [s12, s22]] = RᵀR, R upper triangular
  int n_, m_, N_;
  RegressorData rd_;
  MatrixX a_, Z_, D2_;
};

/// Checks q̇-noise standard deviations: n entries (n ≥ 0; n < 0 skips the count), each finite in [0, 1e3] rad/s
/// (beyond, the noise is not a measurement of q̇). Throws std::invalid_argument "NAME...: reason".
void checkQdNoise(const VectorX& sigma, int n = -1, const char* name = "qd_noise");

/// The noise mean of the law's tracking term, removed. The control regressor Y = [Φ(q, q̇, q̇_r, q̈_r) P_m,
/// Φ_fric(q̇)] and e_s = (q̇_d − q̇) + Λe both take the measured q̇ = q̇° + ν, so with white ν of variance σ_j²
/// E[Yᵀe_s] = Y°ᵀe_s° − Σ_j σ_j² E[∂Y_j/∂q̇_j]ᵀ: a drift of Ŵ by Γ times it, which the data term can only
/// balance at an offset of order σ²/(κλ(Θ_e)) (docs/robustness.md, "The law's bias"). Its friction entries,
/// σ_j² for f_v,j (the column q̇_j) and σ_j² E[s'(q̇_j)] for f_c,j (Stein's lemma, E[s(q̇°+ν)ν] = σ² E[s'(q̇°+ν)],
/// exact for Gaussian ν, so s'(q̇) of the measurement is an unbiased estimate), are added to tracking (N): sigma
/// = σ per joint (n), m the link parameters' count. The link entries (Coriolis and Λ q̈_r terms) are not
/// corrected: measured negligible. A joint with an exact-sign Coulomb term gets its viscous entry only
/// (Model::coulombSlope is 0 there). O(n), noexcept, no allocation.
void addTrackingNoiseMean(const Model& model, const VectorX& sigma, int m, const Eigen::Ref<const VectorX>& qd,
                          VectorX& tracking) noexcept;

/// The compensation for a filter (kind, order, α, λ_d, T), or nullptr when sigma is empty or all zero (off).
/// Checks sigma (checkQdNoise with the model's joint count).
std::unique_ptr<QdNoiseCompensation> makeQdNoiseCompensation(const Model& model, const BaseParameters& bp,
                                                             const VectorX& sigma, NoiseFilterKind kind, int order,
                                                             double alpha, double lambda_d, double dt);

}  // namespace rclrc
