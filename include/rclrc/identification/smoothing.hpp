#pragma once
// Zero-phase smoothing for offline identification and scoring: a log resampled on a uniform grid by linear
// interpolation, then Savitzky–Golay smoothing (a local least-squares polynomial fit, evaluated at the
// sample; non-causal and symmetric, so it adds no phase) of q̇ and τ, and q̈ as the derivative of the same
// fit of q̇. Near the ends, where the centred window does not fit, the first or last full window's fit is
// evaluated at the sample (no padding).
#include "rclrc/identification/log.hpp"

namespace rclrc {

/// Savitzky–Golay filter of `window` (odd, > order) samples and polynomial `order` (≥ 1) on a uniform grid.
class SavitzkyGolay {
 public:
  /// Throws std::invalid_argument for an even window, window ≤ order or order < 1.
  SavitzkyGolay(int window, int order);
  int window() const { return 2 * h_ + 1; }
  /// Smoothed values (derivative = 0) or first derivatives (derivative = 1, per unit of `step`) of each
  /// column of x (K × c, K ≥ window). Writes out (K × c).
  void apply(const MatrixX& x, int derivative, double step, MatrixX& out) const;

 private:
  int h_;
  MatrixX value_, slope_;  // row r: weights that evaluate the fit (or its slope) at offset r − h
};

/// A log on a uniform grid t_i = t_0 + i·dt (i = 0..K−1, the last grid point not after the log's end).
struct UniformLog {
  double t0 = 0.0, dt = 1e-3;
  MatrixX q, qd, qdd, tau;  ///< K × n; q interpolated, q̇ and τ smoothed, q̈ from the smoothed q̇ fit
  int samples() const { return static_cast<int>(q.rows()); }
  double time(int i) const { return t0 + dt * i; }
};

/// Linear interpolation of q, q̇, τ onto the grid, then Savitzky–Golay(window, order) of q̇ (values and
/// derivative) and τ. Throws std::invalid_argument when the grid has fewer samples than the window.
UniformLog smoothJointLog(const JointLog& log, double dt, int window, int order);

/// Linear interpolation of the log's q, q̇ and τ onto t_0 + i·dt, no smoothing (q̈ left empty).
UniformLog resampleJointLog(const JointLog& log, double dt);

/// Standard deviation of white q̇ measurement noise per joint (n), for ControllerConfig::qd_noise: the second
/// difference of consecutive samples, d_k = (h2 q̇_k−1 − (h1+h2) q̇_k + h1 q̇_k+1) / √(h1² + h2² + (h1+h2)²) with
/// the steps h1, h2 around sample k (on uniform steps (q̇_k+1 − 2q̇_k + q̇_k−1)/√6), vanishes on straight lines at
/// any spacing and has variance σ² for white noise, plus the signal's ~Δt²·q⃛ (1e-5 rad/s for q⃛ = 10 rad/s³ at
/// 1 kHz: negligible against noise of 1e-3); the median of |d_k| makes it robust to the few samples around gaps
/// and steps, σ̂ = 1.4826 median|d_k|. Coloured noise
/// (low-passed by the drive) has less power at the Nyquist rate than white noise of its variance, so σ̂ is then an
/// underestimate of its standard deviation but the right scale of its high-frequency part, which is what enters
/// Φ_f's unfiltered α_d Φ1 channel. Throws std::invalid_argument for fewer than 3 samples.
VectorX estimateQdNoise(const JointLog& log);

}  // namespace rclrc
