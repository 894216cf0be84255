#pragma once
// The paper's simulation study (section VI): the plant = the robot model with a smooth Coulomb term, Task 1
// (exciting Fourier trajectory, designed for λ_min of Θ), hold, Task 2 (∞ loops by CLIK), each controller run
// in closed loop at 1 kHz; CSV logs and a JSON summary.
#include <cmath>
#include <string>
#include <vector>

#include "rclrc/control/config.hpp"
#include "rclrc/model/model.hpp"

namespace rclrc {

/// Checked by validateStudyConfig (runStudy calls it): every field's range is stated with it.
struct StudyConfig {
  std::vector<std::string> controllers{"rclrc", "clrc"};  ///< non-empty, adaptive kinds, no repeats
  double duration = 150.0;         ///< simulated time [s], finite, in (0, kMaxStudyDuration]
  double coulomb_smoothing = 0.01;  ///< ε of tanh(q̇/ε) in the plant [rad/s] (NOTES §10), >= 0; 0 = exact sign
  bool regressor_exact_sign = false;  ///< variant: the controllers' regressor uses sign(q̇) instead
  std::string plant = "rk4";       ///< "rk4": rclrc's Simulator; "mujoco": MuJoCo 2.2's dynamics and RK4
  int substeps = 10;               ///< RK4 sub-steps per 1 ms period, in [1, 1000]
  double noise_q = 0.0, noise_qd = 0.0;  ///< std dev of the measurement noise, finite, >= 0
  unsigned seed = 1;               ///< excitation design and noise seed
  long long noise_seed = -1;       ///< the measurement noise's own seed, in [0, 2³²) (-1: seed)
  int candidates = 200;            ///< Task 1 candidates, in [1, 100000]
  int csv_decimation = 10;         ///< one CSV row every this many control steps, >= 1
  std::string config_path;         ///< optional controller YAML (over the paper's defaults)
  /// Plant-only Stribeck friction (regressor mismatch study): f_s = stribeck_ratio · f_c, v_s [rad/s]; 0 = off.
  double stribeck_ratio = 0.0, stribeck_velocity = 0.05;
  double tau_scale = 1.0;          ///< the controllers' torque limits are the model's tau_max times this
  /// Payload change (docs/payload.md): at payload_time t_c the plant's last link gains a point mass
  /// payload_mass [kg] at payload_com [m] (frame n); the schedule is Task 1, a hold until t_c, Task 1 again
  /// from t_c, then a hold (no Task 2). Off when payload_mass is 0. t_c in [Task 1's end, duration).
  double payload_mass = 0.0;
  Vec3 payload_com = Vec3::Zero();
  double payload_time = NAN;
  bool progress = false;           ///< progress bar on stderr
};

/// Longest `duration` runStudy accepts [s] (28 h simulated: hours of wall time).
constexpr double kMaxStudyDuration = 1e5;
/// Step times kept for the percentiles: all of them up to this many steps (1000 s at 1 kHz), beyond that a
/// uniform reservoir sample of this size (fixed seed), so memory does not grow with the run.
constexpr long kStepTimeReservoir = 1L << 20;

/// A value not reached (e.g. the 100 s mark of a 50 s run) or not finite is NaN here and null in summary.json.
struct ControllerResult {
  std::string name;
  double link_error_rel[3] = {NAN, NAN, NAN};  ///< at 30, 100, 150 s (or the end)
  double fric_error_rel[3] = {NAN, NAN, NAN};  ///< absolute ‖W̃_fric‖ when the plant has no friction
  double max_torque_ratio = 0;           ///< max_t,j |τ_j| / τ_max,j of the commanded torque (0: no limits)
  double max_joint_ratio = 0;            ///< max_t,j |q_j − mid_j| / half-range_j (≤ 1: within limits)
  double task1_rms_error = NAN, task2_rms_error = NAN, task2_max_error = NAN;
  double identity_residual_max = 0;  ///< max_t ‖Φ_f W − τ_f‖∞ with the plant's W
  double sigma_e = 0;
  double ls_link_error_rel = NAN;    ///< ‖P(Θ_e⁻¹N_e) − W‖/‖W‖, link part (the data floor, NOTES §10)
  /// At the run's end (docs/notation.md): the plant's W (after a payload change, the new one), the estimate Ŵ,
  /// and the stored data's fit W_e = Θ_e⁻¹N_e (empty before the first selection); N entries each, so that the
  /// error's direction, not only its norm, can be averaged over runs (scripts/estimate_bias.py).
  VectorX W, W_hat, W_e;
  /// `tracking_qd_noise: auto` or `reversal_weight_speed: auto`: the controller's online σ̂ of the q̇ noise
  /// at the end (n); empty otherwise.
  VectorX qd_noise_estimate;
  double step_us_median = NAN, step_us_p99 = NAN;
  double wall_s = 0;
  long saturated_steps = 0;          ///< control steps in which the command was clamped to ±tau_max
  bool finite = true;
  double diverged_at = NAN;  ///< time [s] of the step whose status, torque or estimate was not finite
  const char* stopped_by = "";  ///< why: the step's Status (toString), or "non-finite torque or estimate"
  /// Payload study: link error against the plant's parameters after the change at t_c + 10, 40, 80 s.
  double payload_link_error_rel[3] = {NAN, NAN, NAN};
  /// With expiry_rate or restart_threshold set: the excitation memory's restarts and largest restart
  /// statistic δ (docs/payload.md; 0 when the test is off).
  bool expiry_on = false;
  long restarts = 0;
  double residual_statistic_max = 0;
};

/// Offsets after t_c of the payload marks in summary.json ("+10", "+40", "+80").
constexpr double kPayloadMarks[3] = {10.0, 40.0, 80.0};

struct StudyResult {
  std::string robot, plant;
  int N = 0, m = 0;
  double dt = 1e-3;
  double wall_s = 0;
  double design_s = 0;
  double task1_lambda_min = 0, task1_cond = 0;  ///< of Θ along the ideal Task 1 (unfiltered, 30 s)
  std::vector<ControllerResult> controllers;
  bool payload = false;
  double payload_time = NAN, payload_mass = 0;
  Vec3 payload_com = Vec3::Zero();
};

/// `model` with a point mass `mass` [kg] at `com` [m] (last link's frame) added to its last link (W_n).
Model withPayload(const Model& model, double mass, const Vec3& com);

/// Throws std::invalid_argument naming the option (as `rclrc reproduce` spells it) and the reason.
void validateStudyConfig(const StudyConfig& config);

/// Runs the study and writes DIR/<controller>.csv and DIR/summary.json. Controllers run in parallel threads.
/// Each output is written under a temporary name (NAME.tmp) and renamed when complete, summary.json last; DIR
/// is locked (flock on DIR/.rclrc.lock) for the run, so a second run into DIR fails at once.
StudyResult runStudy(const Model& robot, const StudyConfig& config, const std::string& out_dir);

}  // namespace rclrc
