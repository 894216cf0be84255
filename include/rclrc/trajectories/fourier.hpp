#pragma once
// Task 1: finite Fourier series per joint (Swevers et al. 1997; NOTES §8) that starts and ends at rest.
//
//   q_j(t) = r_j + e(t) [c_j + Δ_j(t)],
//   Δ_j(t) = Σ_{l=1..H} [a_jl/(ω_f l) sin(ω_f l t) - b_jl/(ω_f l) cos(ω_f l t)],
//
// r = the rest posture (home), q_j0 = r_j + c_j the Swevers centre, and e(t) a C² envelope: a quintic
// smoothstep from 0 to 1 on [0, T_r], 1 in between, back to 0 on [T - T_r, T]. Since e, ė, ë vanish at 0 and
// T, q(0) = q(T) = r with q̇ = q̈ = 0 there, for any coefficients, and q̈ is continuous. Outside [0, T]: q = r.
#include <cstdint>
#include <functional>

#include "rclrc/model/model.hpp"

namespace rclrc {

class FourierTrajectory {
 public:
  FourierTrajectory() = default;
  /// rest, offset: n; a, b: n x H; omega_f > 0 [rad/s]; duration T > 0 [s]; ramp T_r in [0, T/2] [s].
  /// Throws std::invalid_argument on inconsistent sizes or values.
  FourierTrajectory(VectorX rest, VectorX offset, MatrixX a, MatrixX b, double omega_f, double duration,
                    double ramp);

  /// q, q̇, q̈ at time t (each pre-sized to n). No allocation.
  void evaluate(double t, VectorX& q, VectorX& qd, VectorX& qdd) const noexcept;

  /// Multiplies joint j's excursion (c_j, a_j., b_j.) by k: its q - r, q̇ and q̈ scale by k.
  void scaleJoint(int j, double k);

  int dof() const { return static_cast<int>(rest_.size()); }
  int harmonics() const { return static_cast<int>(a_.cols()); }
  double omega() const { return omega_; }
  double duration() const { return duration_; }
  double ramp() const { return ramp_; }
  const VectorX& rest() const { return rest_; }      ///< q(0) = q(T) (n)
  const VectorX& offset() const { return offset_; }  ///< c = q_0 - rest (n)
  const MatrixX& a() const { return a_; }            ///< sine coefficients a_jl (n x H)
  const MatrixX& b() const { return b_; }            ///< cosine coefficients b_jl (n x H)

 private:
  VectorX rest_, offset_;
  MatrixX a_, b_;
  double omega_ = 1.0, duration_ = 0.0, ramp_ = 0.0;
};

/// Options of designExcitingTrajectory (defaults: NOTES §8, §10).
struct ExcitationOptions {
  int candidates = 200;                            ///< random candidates drawn
  std::uint64_t seed = 1;                          ///< std::mt19937_64 seed
  double omega_f = 0.15 * 3.14159265358979323846;  ///< fundamental frequency [rad/s]
  int harmonics = 5;                               ///< H
  double duration = 30.0;                          ///< T [s]
  double ramp = 3.0;                               ///< envelope ramp T_r [s]
  double position_margin = 0.1;        ///< each side of [q_min, q_max] shrunk by this fraction of the range
  double velocity_fraction = 0.5;      ///< |q̇_j| <= this * q̇_max,j
  double acceleration_fraction = 0.4;  ///< |q̈_j| <= this * q̈_max,j
  double offset_fraction = 0.5;        ///< c_j drawn uniform in ±offset_fraction * RMS(Δ_j) before scaling
  double check_dt = 0.005;             ///< time grid of the limit checks [s]
  double scale_safety = 0.999;         ///< each joint scaled to this fraction of its largest feasible size
  /// Threads that scale, check and score the candidates (>= 1; the coefficients are drawn first, in order, from
  /// one stream). With more than one the scorer is called concurrently and must be safe for that; the
  /// candidates, their scores and the choice are the same for any count.
  int threads = 1;
};

/// Scores a candidate (larger is better), e.g. λ_min of the excitation matrix along the ideal trajectory.
using ExcitationScorer = std::function<double(const FourierTrajectory&)>;

/// Default score: min over joints of the RMS joint velocity over [0, T] (sampled every 10 ms).
double minRmsVelocityScore(const FourierTrajectory& trajectory);

struct ExcitationDesign {
  FourierTrajectory trajectory;  ///< best candidate, scaled into the limits
  double score = 0.0;            ///< its score
  int best_index = -1;           ///< index of the best candidate among those drawn
};

/// Draws `candidates` random coefficient sets (a, b ~ N(0, 1), offsets as in the options; rest = model.home),
/// scales each joint of each candidate to the largest size that keeps, on the check grid, positions inside
/// the shrunk limits, |q̇| and |q̈| inside their fractions of the limits (times scale_safety), and returns the
/// candidate with the best score. Needs position, velocity and acceleration limits and a home posture
/// strictly inside the shrunk position limits; throws std::invalid_argument otherwise.
ExcitationDesign designExcitingTrajectory(const Model& model, const ExcitationOptions& options = {},
                                          const ExcitationScorer& scorer = minRmsVelocityScore);

}  // namespace rclrc
