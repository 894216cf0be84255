#pragma once
// Controllers behind one real-time interface. step() is noexcept, never allocates, does no I/O and is
// deterministic. Control law (paper eq. (10)): τ = K_c e_s + [Φ(q, q̇, q̇_r, q̈_r) P_m, Φ_fric(q̇)] Ŵ with
// e = q_d − q, e_s = ė + Λe, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė; estimate Ŵ = [P_p W_link; f_v; f_c; f_o].
// Learning (eq. (11)) in the unconditionally stable semi-implicit form of NOTES §7:
//   (Γ⁻¹ + Tκ Q) Ŵ_{k+1} = Γ⁻¹ Ŵ_k + T (Φᵀ e_s + κ b)
// with (Q, b) = (Θ_e, N_e) for rclrc/clrc (before IE: Θ_k, N_k), (Φ_fᵀΦ_f, Φ_fᵀτ_f) for carc, 0 for
// slotine_li. Bounded work per step: a λ_min check of the excitation memory and the refactorization of Γ⁻¹ +
// TκΘ_e after a new Θ_e are each spread over spread_steps periods (config). A newly selected (Θ_e, N_e) is
// used once its factor is complete: the refactorization starts in the period after the selection and takes
// spread_steps periods; until then the previous, consistent pair (Θ_e, N_e) and its factor stay in use. The
// factor in use then forms L⁻¹ (where the AVX2 kernels can), a stage in each period with neither a newer
// factor nor a spread check in progress, after which the law's solve is two mat-vecs instead of two
// substitutions.
// Before IE (ξ = N_k − Θ_k Ŵ, a new matrix each period) and for carc, the factorization is done in full every
// period.
//
// Bad input (wrong sizes, NaN or Inf anywhere, a measured speed beyond ControllerConfig::qd_bound) returns an
// error Status and leaves Ŵ, every filter state and the excitation memory exactly as they were. The safe
// command is then the last valid command (zeros before the first valid step); when cmd.tau itself has the
// wrong size it is left untouched.
//
// The step checks what it computes (compute, then commit): the torque, the filtered sample (finite and below
// kMaxFilteredMagnitude, so that the window sums cannot overflow) and the right-hand side of the law are
// checked before anything changes; the new estimate is solved into a scratch vector and committed with the
// filters only if it is finite. A failure returns Status::NonFiniteResult and the last valid command, with
// Ŵ, the filters and the last command unchanged. Only a failure of the law's solve itself — after the
// memory took the (checked, finite) sample — leaves that sample in the excitation window (and the stages of a
// factor in progress, or of L⁻¹, done); with the validated gain ranges of ControllerConfig::validate it is not
// reachable (docs/safeguards.md).
// After every update Ŵ is projected onto the ball of ControllerConfig::projection_scale (on by default).
#include <cmath>
#include <memory>

#include "rclrc/control/config.hpp"
#include "rclrc/dynamics/data.hpp"
#include "rclrc/learning/excitation_memory.hpp"
#include "rclrc/learning/filtered_regressor.hpp"
#include "rclrc/learning/noise_compensation.hpp"
#include "rclrc/learning/qd_noise_estimator.hpp"
#include "rclrc/learning/reversal_weights.hpp"

namespace rclrc {

enum class Status {
  Ok = 0,
  BadSize,          ///< an input does not have n entries
  NonFinite,        ///< NaN or Inf in an input
  OutOfRange,       ///< a measured |q̇_j| above ControllerConfig::qd_bound (a sensor fault)
  NonFiniteResult,  ///< the step computed a non-finite (or overflowing) torque, filtered sample or estimate
};
/// Largest |entry| of a filtered sample Φ_f, τ_f the excitation memory accepts: T Φ_fᵀΦ_f summed over any
/// window stays finite (1e100² · 1e9 samples ≪ 1.8e308).
constexpr double kMaxFilteredMagnitude = 1e100;
const char* toString(Status s);

struct Measurement {
  VecIn q;   ///< joint positions (n)
  VecIn qd;  ///< joint velocities (n)
};
struct Reference {
  VecIn q_d, qd_d, qdd_d;  ///< desired position, velocity, acceleration (n each)
};
struct Command {
  explicit Command(int n) : tau(VectorX::Zero(n)) {}
  VectorX tau;           ///< joint torques to apply over the next period (n), within the actuator limits
  int saturated = 0;     ///< joints whose command was clamped to ±tau_max in this step
  int rate_limited = 0;  ///< joints whose command change was cut by the torque-rate limit in this step
};

/// The actuator limits of ControllerConfig (saturate, torque_rate_limit) applied in place to tau, given the
/// previous applied command; sets cmd-style counters. noexcept, no allocation.
void applyActuatorLimits(const Model& model, const ControllerConfig& config, const VectorX& tau_prev, VectorX& tau,
                         int& saturated, int& rate_limited) noexcept;

class Controller {
 public:
  virtual ~Controller() = default;
  virtual Status step(const Measurement& meas, const Reference& ref, Command& cmd) noexcept = 0;
  virtual void reset() noexcept = 0;
  virtual ControllerKind kind() const noexcept = 0;
  virtual int dof() const noexcept = 0;
};

/// rclrc, clrc, slotine_li and carc: one adaptive law, differing in the prediction-error term.
class AdaptiveController final : public Controller {
 public:
  /// Keeps a reference to model (must outlive the controller). Throws std::invalid_argument on a bad config.
  AdaptiveController(const Model& model, const ControllerConfig& config);
  Status step(const Measurement& meas, const Reference& ref, Command& cmd) noexcept override;
  void reset() noexcept override;
  ControllerKind kind() const noexcept override { return cfg_.kind; }
  int dof() const noexcept override { return n_; }

  /// What learn() does with a sample.
  enum class LearnMode {
    Full,         ///< filters, excitation memory and the learning law
    FiltersOnly,  ///< filters only: Ŵ and the memory are unchanged (e.g. before a log's training range)
  };
  /// Open-loop learning from a measured sample, for logs (`rclrc replay`): the step's filtered regressor,
  /// excitation memory and learning law with the tracking term Φᵀe_s off (no reference is known) and
  /// `tau_applied` (n) — the torque applied over the period that ended at this sample — in place of the last
  /// command. Same real-time contract and input checks as step() (no command is produced).
  Status learn(const Measurement& meas, const Eigen::Ref<const VectorX>& tau_applied,
               LearnMode mode = LearnMode::Full) noexcept;

  int numParameters() const noexcept { return N_; }  ///< N = m + 3n
  const BaseParameters& baseParameters() const noexcept { return bp_; }
  const VectorX& estimate() const noexcept { return W_; }  ///< Ŵ (N)
  /// [Φ(q, q̇, q̇_r, q̈_r) P_m, Φ_fric(q̇)] of the last accepted step (n × N; zero before the first), formed on each
  /// call: the step itself computes only Y Ŵ and Yᵀe_s, in O(n) (controlProducts), so this is for inspection,
  /// not for the real-time loop (it does not allocate, but costs a full regressor).
  const MatrixX& regressorMatrix() const noexcept;
  const MatrixX& filteredRegressor() const noexcept;  ///< Φ_f of the last step (n × N)
  const VectorX& filteredTorque() const noexcept;     ///< τ_f of the last step (n)
  const ExcitationMemory& memory() const noexcept { return memory_; }
  const VectorX& slidingError() const noexcept { return es_; }  ///< e_s of the last step
  const ControllerConfig& config() const noexcept { return cfg_; }
  /// memory().selectionVersion() of the Θ_e the learning law uses now (-1: none yet, e.g. before IE).
  std::int64_t adoptedSelection() const noexcept { return factored_excited_ ? factored_version_ : -1; }
  /// True when the law's solve goes through L⁻¹ of the factor in use (StagedCholesky::hasInverse()).
  bool solvesByInverse() const noexcept { return active_.hasInverse(); }
  /// The true estimate vector of a model's parameters in this controller's ordering: [P_p W_link; W_fric].
  VectorX trueParameters(const Model& plant) const;
  /// The projection set (ControllerConfig::projection_scale): center W_nom (the controller's model's own
  /// parameters) and radius R in the Γ⁻¹ metric; R = 0 when projection is off.
  const VectorX& projectionCenter() const noexcept { return W_nom_; }
  double projectionRadius() const noexcept { return std::sqrt(R2_); }
  /// ‖Ŵ − W_nom‖_Γ⁻¹ of the current estimate.
  double projectionDistance() const noexcept;
  /// Updates whose result was projected back onto the ball since construction or reset().
  std::int64_t projections() const noexcept { return projections_; }
  /// The measured-speed bound in use (n): ControllerConfig::qd_bound or its default.
  const VectorX& speedBound() const noexcept { return qd_bound_; }
  /// The q̇-noise compensation in use (ControllerConfig::qd_noise), nullptr when off.
  const QdNoiseCompensation* noiseCompensation() const noexcept { return noise_.get(); }
  /// The row weights near reversals in use (ControllerConfig::reversal_weight_speed), nullptr when off.
  const ReversalWeights* reversalWeights() const noexcept { return rev_.get(); }
  /// √ω_j of the per-joint row weights in use (ControllerConfig::joint_weights; n), empty when off.
  const VectorX& jointRootWeights() const noexcept { return joint_root_; }
  /// The online q̇-noise estimate of `tracking_qd_noise: auto` or `reversal_weight_speed: auto`, nullptr
  /// otherwise. It takes every sample step() or learn() accepts.
  const QdNoiseEstimator* qdNoiseEstimator() const noexcept { return qd_est_.get(); }

 private:
  bool usesMemory() const noexcept {
    return cfg_.kind == ControllerKind::Rclrc || cfg_.kind == ControllerKind::Clrc;
  }
  const Model& model_;
  ControllerConfig cfg_;
  int n_, m_, N_;
  BaseParameters bp_;
  RegressorData rd_;
  std::unique_ptr<FilteredRegressorBase> filt_;
  ExcitationMemory memory_;
  std::unique_ptr<QdNoiseCompensation> noise_;  // ControllerConfig::qd_noise (nullptr: off)
  bool plain_factored_ = false;                 // active_ holds the factor of Γ⁻¹ alone (the PD guard)
  bool noise_in_filter_ = false;                // the filter evaluates noise_ (and corrects Φ2's mean)
  bool weights_auto_ = false;                   // rev_ with v_0 = k σ̂ (fixed at construction)
  bool tracking_auto_ = false;                  // cfg_.trackingNoiseAuto(), fixed at construction
  std::unique_ptr<QdNoiseEstimator> qd_est_;    // either auto option (nullptr: neither)
  std::unique_ptr<ReversalWeights> rev_;        // ControllerConfig::reversal_weight_speed (nullptr: off)
  VectorX rev_speed_;                           // k σ̂ with reversal_weight_speed: auto
  VectorX joint_root_, row_root_;               // √ω (joint_weights; empty: off); its product with rev_'s
  bool factorNow(bool inverse = false) noexcept;  // active_ ← Cholesky of A_, in full; false if it failed
  // Filters, memory and law for one sample; tmpN_ holds the tracking term T-less (Φᵀ e_s, or 0). Returns
  // false (nothing committed but what the header says) if a computed quantity is not finite.
  // input_given: the filter's input for meas is already in its momentumInput() (Φ1, Φ2, Φ_G, Φ_fric) or
  // transformsInput() (the joint transforms), from step()'s pass.
  bool adapt(const Measurement& meas, const Eigen::Ref<const VectorX>& tau_applied, bool input_given) noexcept;
  void prepareWeights(const Eigen::Ref<const VectorX>& qd) noexcept;  // rev_->prepare with v_0 or k σ̂
  void project(VectorX& W, VectorX& gW) noexcept;  // onto the ball; gW = Γ⁻¹W kept consistent
  void applyGinv(const VectorX& W, VectorX& out) const noexcept {  // out = Γ⁻¹W
    if (ginv_diagonal_) out = ginv_diag_.cwiseProduct(W);
    else out.noalias() = Ginv_ * W;
  }
  bool ginv_diagonal_ = false;
  VectorX ginv_diag_;
  VectorX W_, W_next_, gW_, gW_next_, rhs_, xi_, tmpN_, b_e_;  // b_e_: N_e of the factored Θ_e; gW_ = Γ⁻¹Ŵ
  VectorX W_nom_, g_nom_, dW_, qd_bound_;  // projection center, Γ⁻¹W_nom, scratch; speed bound
  double R2_ = 0.0;
  std::int64_t projections_ = 0;
  MatrixX Ginv_, A_;
  StagedCholesky active_;   // factor of Γ⁻¹ + TκQ in use
  StagedCholesky pending_;  // factor of Γ⁻¹ + TκΘ_e for a newer Θ_e, in progress
  VectorX pending_b_;       // its N_e
  std::int64_t factored_version_ = -1, pending_version_ = -1, failed_version_ = -1;
  bool factored_excited_ = false;
  // regressorMatrix(): the last accepted step's inputs, its workspace and result.
  VectorX last_q_, last_qd_, last_qr_d_, last_qr_dd_;
  bool stepped_ = false;
  mutable RegressorData rd_y_;
  mutable MatrixX Y_;
  VectorX e_, ed_, es_, es_next_, qr_d_, qr_dd_, tau_, tau_prev_, eps_;
};

/// Known-parameter references: computed torque τ = M(q)(q̈_d + 2Λė + Λ²e) + C q̇ + G + F, and pd: τ = K_c e_s.
class ModelBasedController final : public Controller {
 public:
  ModelBasedController(const Model& model, const ControllerConfig& config);
  Status step(const Measurement& meas, const Reference& ref, Command& cmd) noexcept override;
  void reset() noexcept override { tau_prev_.setZero(); }
  ControllerKind kind() const noexcept override { return cfg_.kind; }
  int dof() const noexcept override { return model_.dof(); }

 private:
  const Model& model_;
  ControllerConfig cfg_;
  Data data_;
  VectorX e_, ed_, es_, a_, tau_prev_, qd_bound_;
};

/// Factory for every kind.
std::unique_ptr<Controller> makeController(const Model& model, const ControllerConfig& config);

/// Shared input validation (sizes, finiteness) of the real-time step.
Status validateInput(int n, const Measurement& meas, const Reference& ref, const Command& cmd) noexcept;

}  // namespace rclrc
