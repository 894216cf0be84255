#pragma once
// Shared pieces of the reference trajectories: the quintic smoothstep (C² rest-to-rest blend) and a limit
// report over a sampled trajectory.
#include <functional>

#include "rclrc/model/model.hpp"

namespace rclrc {

/// Quintic smoothstep s(u) = 10u³ - 15u⁴ + 6u⁵ clamped to [0, 1]; s, s', s'' with s'(0) = s''(0) = s'(1) =
/// s''(1) = 0, so blends built from it are C² at both ends.
struct Smoothstep {
  double s, ds, dds;
};
inline Smoothstep smoothstep5(double u) noexcept {
  if (u <= 0.0) return {0.0, 0.0, 0.0};
  if (u >= 1.0) return {1.0, 0.0, 0.0};
  const double u2 = u * u, w = 1.0 - u;
  return {u2 * u * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * w * w, 60.0 * u * w * (1.0 - 2.0 * u)};
}
/// ∫₀ᵘ s(v) dv = 2.5u⁴ - 3u⁵ + u⁶ for u in [0, 1] (0.5 at u = 1).
inline double smoothstep5Integral(double u) noexcept {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 0.5 + (u - 1.0);
  const double u4 = u * u * u * u;
  return u4 * (2.5 - 3.0 * u + u * u);
}

/// Evaluates a joint trajectory at t: q, q̇, q̈ (each n, pre-sized).
using TrajectoryFunction = std::function<void(double t, VectorX& q, VectorX& qd, VectorX& qdd)>;

/// How much of the model's limits a trajectory uses, sampled every dt on [t0, t1].
struct LimitUsage {
  double max_velocity_ratio = 0.0;  ///< max_j,t |q̇_j| / q̇_max,j (0 when the model has no velocity limits)
  double max_acceleration_ratio = 0.0;  ///< max_j,t |q̈_j| / q̈_max,j (0 when none)
  double min_position_margin = 0.0;    ///< min_j,t distance to the nearer position limit / range_j (< 0: out)
  double max_acceleration_jump = 0.0;  ///< max_j,k |q̈_j(t_k+1) - q̈_j(t_k)| (continuity diagnostic)
  int worst_velocity_joint = -1, worst_acceleration_joint = -1;
};
LimitUsage measureLimitUsage(const Model& model, const TrajectoryFunction& f, double t0, double t1,
                             double dt);

}  // namespace rclrc
