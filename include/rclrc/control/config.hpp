#pragma once
// Controller gains and options (YAML schema in README "Controller configuration"). Defaults are the paper's
// simulation settings (section VI) — τ_d = 30 s, Λ = 10 I, Γ = 0.2 I, κ = 1, K_c = diag(20,20,20,20,8,8,5) on a
// 7-joint robot (20 per joint otherwise), λ_d = 50, T = 1 ms, Ŵ(0) = 0 — except four remedies for q̇ noise,
// chosen on measurements (docs/robustness.md): the learning filter L² at α = 10 instead of the paper's L at
// α = 5 (filter_order = 1 with alpha = 5 is the paper's exactly), reversal_weight_speed and
// tracking_qd_noise on auto (both from the online noise estimate; they leave noise-free data nearly alone),
// and joint_weights on auto (per-joint row weights from the model's mass matrix).
#include <string>

#include "rclrc/model/model.hpp"
#include "rclrc/regressors/base_parameters.hpp"

namespace rclrc {

enum class ControllerKind { Rclrc, Clrc, SlotineLi, Carc, ComputedTorque, Pd };

/// "rclrc", "clrc", "slotine_li", "carc", "computed_torque", "pd".
const char* toString(ControllerKind kind);
/// Inverse of toString; throws std::invalid_argument listing the valid names.
ControllerKind controllerKindFromString(const std::string& name);

struct ControllerConfig {
  ControllerKind kind = ControllerKind::Rclrc;
  double dt = 1e-3;                ///< control period T [s]
  double alpha = 10.0;             ///< filter L(s) = α/(s+α) [rad/s] (the paper: 5, with filter_order 1)
  /// Relative degree of the learning filter: 1 = L (the paper's), 2 = L² (SecondOrderFilteredRegressor;
  /// robust to q̇ noise, docs/robustness.md).
  int filter_order = 2;
  double tau_d = 30.0;             ///< excitation window [s]
  VectorX Lambda;                  ///< Λ (n), sliding-surface gains [1/s]
  MatrixX Gamma;                   ///< Γ (N × N, SPD), learning rates
  double kappa = 1.0;              ///< κ, weight of the prediction error
  VectorX K_c;                     ///< K_c (n), feedback gains [N m s/rad]
  double lambda_d = 50.0;          ///< DDF bandwidth of the CLRC baseline [rad/s]
  double sigma = 0.0;              ///< IE threshold σ on λ_min(Θ)
  double accept_min_speed = 0.05;  ///< a new Θ_e is accepted only while ‖q̇‖ ≥ this [rad/s] (NOTES §10)
  int block_steps = 100;           ///< excitation-window granularity [steps]
  int check_every = 10;            ///< λ_min(Θ) check decimation [steps]
  /// Keep a new Θ_e only if λ_min grows by more than this factor (0: eq. (9)).
  double selection_margin = 0.0;
  /// Expiry of the stored data (docs/payload.md; both 0 = the paper's rule, Θ_e kept forever).
  /// expiry_rate λ_x [1/s]: the stored score ages, σ_e e^{−λ_x (t − t_e)}, so that a newer window can win.
  /// restart_threshold θ: restart the selection on new data when the window leaves the stored data's fit
  /// Θ_e⁻¹N_e by more than θ (relative parameter change; CUSUM). ExcitationMemory::Expiry.
  double expiry_rate = 0.0;
  double restart_threshold = 0.0;
  /// After a restart the window takes no sample for restart_settle [s]: the filtered samples of the first
  /// seconds after a change still carry the old plant (≈ e^{−αt}(1 + αt) of it for L²; below 1e-7 after
  /// 2 s at the default α = 10), and the test can fire within one second (docs/payload.md).
  double restart_settle = 2.0;
  /// Steps over which the O(N³) work of a λ_min check (Cholesky) and of the refactorization of
  /// Γ⁻¹ + TκΘ_e after a new Θ_e is spread (1: each in one step). Bounds the worst-case step; see README.
  /// At most one step per 8-column panel of the N × N factor (larger values act as ⌈N/8⌉).
  int spread_steps = 4;
  int iterations_per_step = 2;  ///< inverse iterations per step of a spread check (0: until converged)
  /// Inverse iterations of a check before its eigen-solve fallback (~120 µs in one step for N = 64). Slow
  /// convergence happens early in the window filling, when λ_min jumps far above σ_e; 50 (25 steps at 2 per
  /// step) avoids most fallbacks there (docs/speed.md).
  int max_iterations = 50;
  /// Actuator limits, applied to every command as the last step (the libfranka/ros2_control place): clamp to
  /// the model's tau_max when it has torque limits (on by default), then an optional rate limit
  /// |τ_k − τ_k−1| ≤ torque_rate_limit·T per joint (empty: off; the Panda's is 1000 N m/s). The learning uses the
  /// limited torque, which is the one applied (Command reports what was limited).
  bool saturate = true;
  VectorX torque_rate_limit;  ///< [N m/s] (n), empty = no rate limit
  /// Measurement plausibility: a step whose measured |q̇_j| exceeds qd_bound_j is rejected (Status::OutOfRange)
  /// before anything changes — a speed far beyond the joint's limit is a sensor fault, and it would enter the
  /// excitation memory for τ_d seconds. [rad/s or m/s] (n); empty: 10 × the model's velocity limit (100 where
  /// the model has none).
  VectorX qd_bound;
  /// q̇ measurement noise: standard deviation σ_j of white noise on the measured q̇_j [rad/s or m/s] (n), for the
  /// errors-in-variables compensation of Θ (QdNoiseCompensation; docs/robustness.md): each sample adds
  /// T (Φ_fᵀΦ_f − B), B the noise's expected part. Empty or all zero: off (the default). Used by rclrc and clrc
  /// (the excitation memory); with it on, the law uses no window data before the first selection (the PD guard:
  /// only a certified positive-definite Θ_e enters the law). Estimate σ at rest or from the second difference of
  /// q̇ (README).
  VectorX qd_noise;
  /// q̇ measurement noise σ_j [rad/s or m/s] (n) that the law's tracking term Yᵀe_s is corrected for
  /// (addTrackingNoiseMean; docs/robustness.md, "The law's bias"): Y and e_s share the measured q̇, so Yᵀe_s
  /// has a noise mean that drifts Ŵ; its friction entries are added back each step. Empty: σ̂ instead while
  /// tracking_qd_noise_auto (the default); all zero: off. A given σ_j > 0 needs a smooth Coulomb shape
  /// (coulomb_smoothing > 0) on its joint. Every adaptive controller; combines with qd_noise and
  /// reversal_weight_speed. The correction is a bounded term in Ŵ̇, so the law's errors stay uniformly
  /// ultimately bounded (docs/safeguards.md).
  VectorX tracking_qd_noise;
  /// `tracking_qd_noise: auto` (the default): σ estimated online from the measured q̇ (QdNoiseEstimator,
  /// the second difference of q̇) instead of given. A given tracking_qd_noise (non-empty; all zero: off)
  /// wins over auto. On a joint with an exact-sign Coulomb term only the viscous entry is corrected (the
  /// sign's noise mean has no bounded per-sample estimate), where a given σ_j > 0 is refused.
  bool tracking_qd_noise_auto = true;
  /// Row weights near velocity reversals (ReversalWeights; docs/robustness.md): the memory takes row j of
  /// (Φ_f, τ_f) with weight (1 − z_j)^p, z_j = L^r[exp(−(q̇_j/v_0)²)] the filtered share of samples near a reversal
  /// of joint j, so that Θ = Σ T Φ_fᵀ D Φ_f (weighted least squares; the identity, hence the law's stability
  /// argument, holds row by row). reversal_weight_speed v_0 [rad/s or m/s]: a given speed > 0 wins over auto;
  /// a few times the q̇ noise's σ. Used by rclrc and clrc (the excitation memory); a given speed is not
  /// combined with qd_noise. Off: reversal_weight_speed = 0 and reversal_weight_speed_auto = false.
  double reversal_weight_speed = 0.0;
  double reversal_weight_power = 3.0;  ///< p
  /// `reversal_weight_speed: auto` (the default): v_0,j = reversal_weight_noise_factor · σ̂_j with σ̂ the
  /// online q̇-noise estimate (QdNoiseEstimator, shared with tracking_qd_noise: auto), so that the weights
  /// follow the noise they guard against: on noise-free data (σ̂ ≈ 0) every row keeps its full weight but
  /// at an exact rest. Acts only while reversal_weight_speed = 0 and qd_noise is off (auto yields to a given
  /// σ there, whose bias correction assumes unweighted rows).
  bool reversal_weight_speed_auto = true;
  double reversal_weight_noise_factor = 3.0;  ///< k of the auto speed, > 0
  /// Per-joint row weights of the learning data (weighted least squares across the joints' equations, as
  /// Gautier's IDIM-WLS weights them by each joint's error deviation; docs/robustness.md, "Per-joint
  /// weights"): the memory takes row j of (Φ_f, τ_f) with weight ω_j, times the reversal weight, so that
  /// Θ = Σ T Φ_fᵀ D Φ_f; the identity, hence the law's stability argument, holds row by row. joint_weights
  /// (n, each in (0, 1e6]): given weights, which win over auto. Used by rclrc and clrc (the excitation
  /// memory); not combined with qd_noise, whose bias correction assumes unweighted rows.
  VectorX joint_weights;
  /// `joint_weights: auto` (the default): ω = autoJointWeights(model), from the model's own mass matrix at
  /// its home posture; `none` turns the weights off. Yields to qd_noise.
  bool joint_weights_auto = true;
  /// Parameter projection (robust-adaptive safeguard, docs/safeguards.md): after every update Ŵ is projected,
  /// in the Γ⁻¹ metric, onto the ball ‖Ŵ − W_nom‖_Γ⁻¹ ≤ projection_scale · ‖W_nom‖_Γ⁻¹ around the controller's
  /// own model parameters W_nom. Projection in that metric never increases ½W̃ᵀΓ⁻¹W̃ when the true parameters
  /// are in the ball, so the stability argument is kept and Ŵ stays bounded under any finite data.
  /// 0: off (the paper's law).
  double projection_scale = 5.0;
  /// Explicit Euler law (diverges with the paper's gains; for comparison only).
  bool explicit_update = false;
  VectorX W0;  ///< initial estimate Ŵ(0) (N), zeros by default
  BaseParameterMethod base_method = BaseParameterMethod::Rpna;

  /// The options as they act: reversal weights on (a given speed, or auto); their speeds from σ̂ (auto, no
  /// given speed, qd_noise off); the tracking correction from σ̂ (auto, no given σ).
  bool reversalWeightsOn() const noexcept { return reversal_weight_speed > 0.0 || reversalWeightsAuto(); }
  bool reversalWeightsAuto() const noexcept {
    return reversal_weight_speed_auto && reversal_weight_speed == 0.0 && !qdNoiseOn();
  }
  /// The q̇-noise compensation of Θ acts (qd_noise has an entry > 0).
  bool qdNoiseOn() const noexcept { return qd_noise.size() != 0 && qd_noise.cwiseAbs().maxCoeff() > 0.0; }
  bool trackingNoiseAuto() const noexcept { return tracking_qd_noise_auto && tracking_qd_noise.size() == 0; }
  /// Per-joint row weights act: given, or auto (no given weights, qd_noise off).
  bool jointWeightsOn() const noexcept { return joint_weights.size() != 0 || jointWeightsAuto(); }
  bool jointWeightsAuto() const noexcept {
    return joint_weights_auto && joint_weights.size() == 0 && !qdNoiseOn();
  }

  /// The paper's defaults for a model whose estimate has N = m + 3n entries.
  static ControllerConfig paperDefaults(const Model& model, int N,
                                        ControllerKind kind = ControllerKind::Rclrc);
  /// Throws std::invalid_argument naming the field and the reason (sizes, positivity, finiteness, Γ SPD, an
  /// excitation memory of more than 1 GiB: tau_d / (block_steps dt) blocks of N(N+1)/2 + N doubles, and the
  /// numerical ranges of README "Controller configuration": Λ_j T ≤ 1, K_c ≤ 1e6, κ ≤ 1e6, the eigenvalues
  /// of Γ in [1e-9, 1e6], |W0| ≤ 1e12 — beyond them the step's arithmetic can overflow).
  void validate(int n, int N) const;
};

/// The weights of `joint_weights: auto` (n): ω_j = min(1e6, (max_k ‖M_k‖ / ‖M_j‖)²), M_j row j of the model's
/// mass matrix at model.home. White q̇ noise n enters row j of Φ_f W through the filter's α_d Φ1 (L) or
/// α(L − L²)[Φ1] (L²) term as (M n)_j, so ω_j is the inverse of that term's variance, the heaviest joint's
/// weight 1 (the cap keeps Θ's scale within double's reach where a model gives a joint almost no inertia).
VectorX autoJointWeights(const Model& model);

/// Reads a YAML config over the paper's defaults; throws LoadError "<file>: <field>: <reason>".
/// Scalars or per-joint lists for Lambda and K_c; Gamma a scalar, a list of N (diagonal) or an N × N list.
ControllerConfig loadControllerConfig(const std::string& path, const Model& model, int N,
                                      const ControllerConfig* base = nullptr);
/// `base`: the values the file is read over (nullptr: the paper's defaults).
ControllerConfig parseControllerConfig(const std::string& yaml, const Model& model, int N,
                                       const std::string& source = "<string>",
                                       const ControllerConfig* base = nullptr);

}  // namespace rclrc
