#include "rclrc/trajectories/common.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rclrc {

LimitUsage measureLimitUsage(const Model& model, const TrajectoryFunction& f, double t0, double t1,
                             double dt) {
  const int n = model.dof();
  const JointLimits& L = model.limits;
  VectorX q(n), qd(n), qdd(n), qdd_prev(n);
  LimitUsage u;
  u.min_position_margin = std::numeric_limits<double>::infinity();
  const long K = std::lround((t1 - t0) / dt);
  for (long k = 0; k <= K; ++k) {
    f(t0 + static_cast<double>(k) * dt, q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      if (L.hasVelocity() && std::abs(qd[j]) / L.qd_max[j] > u.max_velocity_ratio) {
        u.max_velocity_ratio = std::abs(qd[j]) / L.qd_max[j];
        u.worst_velocity_joint = j;
      }
      if (L.hasAcceleration() && std::abs(qdd[j]) / L.qdd_max[j] > u.max_acceleration_ratio) {
        u.max_acceleration_ratio = std::abs(qdd[j]) / L.qdd_max[j];
        u.worst_acceleration_joint = j;
      }
      if (L.hasPosition())
        u.min_position_margin =
            std::min(u.min_position_margin,
                     std::min(q[j] - L.q_min[j], L.q_max[j] - q[j]) / (L.q_max[j] - L.q_min[j]));
    }
    if (k > 0)
      u.max_acceleration_jump = std::max(u.max_acceleration_jump, (qdd - qdd_prev).lpNorm<Eigen::Infinity>());
    qdd_prev = qdd;
  }
  if (!L.hasPosition()) u.min_position_margin = 0.0;
  return u;
}

}  // namespace rclrc
