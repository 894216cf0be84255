#pragma once
// Joint logs: measured (or simulated) samples of t, q, q̇ and τ, read once into one structure that every
// identification method and the scorer take (docs/logs.md has the format).
//
// CSV format. A header line names the columns; it must hold `t`, `q1..qn`, `qd1..qn` and `tau1..taun` (n ≥ 1,
// each numbered 1..n); other named columns are allowed and ignored (e.g. the study's `q_d1`, `e1`, `sigma_e`),
// so `rclrc reproduce`'s <controller>.csv is a log. Every data line has as many cells as the header, each a
// finite decimal number; t strictly increases. Lines may end in CR LF; blank lines are not allowed except at
// the end. τ_k is read as the joint torque at t_k (see TorqueHold for how it is held between samples).
#include <string>
#include <vector>

#include "rclrc/model/loaders.hpp"
#include "rclrc/spatial/spatial.hpp"

namespace rclrc {

struct JointLog {
  std::string source;  ///< the file it was read from (for messages and summaries)
  VectorX t;           ///< sample times [s] (K), strictly increasing
  MatrixX q, qd, tau;  ///< K × n each: joint positions [rad], velocities [rad/s], torques [N m]

  int samples() const { return static_cast<int>(t.size()); }
  int dof() const { return static_cast<int>(q.cols()); }
  double duration() const { return t.size() ? t[t.size() - 1] - t[0] : 0.0; }
  /// Median of the steps t_k+1 − t_k [s].
  double medianStep() const;

  struct Gap {
    int index;    ///< the step from sample index−1 to sample index
    double t;     ///< t_index−1 [s]
    double step;  ///< its length [s]
  };
  /// Steps longer than `threshold` seconds, in order.
  std::vector<Gap> gaps(double threshold) const;
};

/// Reads a CSV log; throws LoadError "<file>: line L, column C (<name>): <reason>" for a missing or extra
/// cell, a non-numeric or non-finite cell, a non-increasing time, a missing or misnumbered column; with
/// expected_dof ≥ 1, a log whose joint count differs is rejected as well.
JointLog loadJointLog(const std::string& path, int expected_dof = -1);
/// The same from CSV text; `source` names it in messages.
JointLog parseJointLog(const std::string& csv_text, const std::string& source = "<string>", int expected_dof = -1);

}  // namespace rclrc
