#pragma once
// Task 2 (NOTES §8): five ∞-like loops of the flange (lemniscate of Gerono) in a horizontal plane of frame 0,
//   p_d(φ) = p_c + [A sin φ; (A/2) sin 2φ; 0],  R_d = const,
// three slow loops then two fast ones, with a C² phase φ(t): φ̇ rises from 0 to ω_s = 2π/T_slow (quintic
// smoothstep over T_ramp), switches to ω_f = 2π/T_fast (smoothstep over T_switch, centred on φ = 6π) and
// falls back to 0 (over T_ramp) exactly at φ = 10π, then rests. Motion time = 3 T_slow + 2 T_fast + T_ramp.
//
// Joint references by second-order closed-loop inverse kinematics (6-D task, n >= 6):
//   q̈ = J⁺(ẍ_d - J̇q̇ + K_d(ẋ_d - Jq̇) + K_p e_x) + (I - J⁺J)(-K_n(q - q_home) - D_n q̇),
// e_x = [e_o; p_d - p], e_o = 2 sgn(w) v of the quaternion (w, v) of R_d Rᵀ, J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹.
// Integrated offline by RK4 (`substeps` per table period) from the posture q_s that puts the flange at p_d(0)
// with R_d and has (I - J⁺J)(q_s - q_home) = 0 (static IK from home), so q̈(0) = 0. Stored at the table period
// with q, q̇ and q̈ = the CLIK law's value; evaluate() interpolates by quintic Hermite (C², consistent).
#include "rclrc/dynamics/data.hpp"

namespace rclrc {

struct LemniscateOptions {
  // Defaults (Panda): motion 40 s then 10 s of rest; fast loops use 47 % of q̇_max and 32 % of q̈_max (joint
  // 2).
  double amplitude = 0.2;             ///< A [m]: x extent ±A, y extent ±A/2
  double slow_period = 10.0;          ///< T_slow, period of one slow loop [s]
  double fast_period = 4.0;           ///< T_fast [s]
  double ramp_time = 2.0;             ///< T_ramp of the start and the stop [s]
  double switch_time = 2.0;           ///< T_switch of the slow -> fast change [s]
  double duration = 50.0;             ///< length of Task 2 including the final rest [s]
  Vec3 center_offset = Vec3::Zero();  ///< p_c = flange position at home + this [m], frame 0
  double table_dt = 1e-3;             ///< sample period of the stored table [s]
  int substeps = 1;                   ///< RK4 steps per table period (1 ms: path error ~5e-12 m on the Panda)
  double kp = 400.0, kd = 40.0;       ///< task-space gains K_p, K_d (scalar times I)
  double kn = 25.0, dn = 10.0;        ///< nullspace posture gains K_n, D_n
  double damping = 0.0;               ///< λ of the damped pseudo-inverse (0: plain)
};

class LemniscateTrajectory {
 public:
  LemniscateTrajectory() = default;
  /// Solves the start posture and integrates the CLIK table. Throws std::invalid_argument on n < 6, bad
  /// options (negative segment lengths, motion longer than duration) or when the static IK fails.
  LemniscateTrajectory(const Model& model, const LemniscateOptions& options = {});

  /// q_d, q̇_d, q̈_d at local time t (0 = start of Task 2), clamped to [0, duration]. No allocation.
  void evaluate(double t, VectorX& q, VectorX& qd, VectorX& qdd) const noexcept;
  /// Desired flange position, velocity, acceleration (frame 0) at local time t.
  void path(double t, Vec3& p, Vec3& v, Vec3& a) const noexcept;
  /// Phase φ, φ̇, φ̈ at local time t.
  void phase(double t, double& phi, double& dphi, double& ddphi) const noexcept;

  double duration() const { return options_.duration; }
  double motionEnd() const { return t_seg_[5]; }  ///< time at which the flange comes to rest
  /// max(|q̇|∞, |q̈|∞) of the last sample: the step evaluate() makes when it clamps after the end. The
  /// nullspace motion left at motionEnd() decays like (1 + 5t) e^{-5t} with the default K_n, D_n: keep >= ~8
  /// s of rest.
  double endResidual() const;
  const VectorX& startPosture() const { return q_start_; }
  const Vec3& center() const { return p_c_; }
  const Mat3& orientation() const { return R_d_; }  ///< R_d, flange axes in frame 0
  const LemniscateOptions& options() const { return options_; }
  /// The stored samples: column k is time k * table_dt (n x K each).
  const MatrixX& tableQ() const { return Q_; }
  const MatrixX& tableQd() const { return Qd_; }
  const MatrixX& tableQdd() const { return Qdd_; }

 private:
  LemniscateOptions options_;
  VectorX q_start_;
  Vec3 p_c_ = Vec3::Zero();
  Mat3 R_d_ = Mat3::Identity();
  double w_slow_ = 0.0, w_fast_ = 0.0;
  double t_seg_[6] = {0, 0, 0, 0, 0, 0};    ///< segment boundaries of φ̇
  double phi_seg_[6] = {0, 0, 0, 0, 0, 0};  ///< φ at those boundaries
  MatrixX Q_, Qd_, Qdd_;
};

}  // namespace rclrc
