#pragma once
// The reference of the paper's simulation study (Fig. 2), all times configurable:
//   [0, T1]                 Task 1 (FourierTrajectory, starts and ends at rest at its rest posture)
//   [T1, t_a]               hold at the rest posture
//   [t_a, t_a + T_tr]       quintic rest-to-rest transition to the Task 2 start posture (C²)
//   [t_a + T_tr, t_2]       hold
//   [t_2, t_2 + T_2]        Task 2 (LemniscateTrajectory), then hold its last posture.
// Every junction is at rest with q̈ = 0, so q̈_d is continuous everywhere.
#include "rclrc/trajectories/fourier.hpp"
#include "rclrc/trajectories/lemniscate.hpp"

namespace rclrc {

struct StudyOptions {
  double transition_start = 80.0;     ///< t_a [s]
  double transition_duration = 15.0;  ///< T_tr [s]
  double task2_start = 100.0;         ///< t_2 [s]
};

class StudyTrajectory {
 public:
  /// Builds Task 2 for `model` (static IK + CLIK table). Throws std::invalid_argument when the schedule does
  /// not fit (T1 <= t_a, t_a + T_tr <= t_2) or the sizes disagree.
  StudyTrajectory(const Model& model, FourierTrajectory task1, const LemniscateOptions& task2_options = {},
                  const StudyOptions& options = {});
  /// The same with Task 2 built beforehand (it does not depend on Task 1: `rclrc reproduce` builds it while
  /// Task 1 is designed). Throws as above; also when the two tasks' joint counts differ.
  StudyTrajectory(FourierTrajectory task1, LemniscateTrajectory task2, const StudyOptions& options = {});

  /// q_d, q̇_d, q̈_d at any t (each pre-sized to n); before 0 as at 0, after the end clamped. No allocation.
  void evaluate(double t, VectorX& q, VectorX& qd, VectorX& qdd) const noexcept;

  double duration() const { return options_.task2_start + task2_.duration(); }  ///< end of Task 2
  double task1End() const { return task1_.duration(); }
  double task2Start() const { return options_.task2_start; }
  const FourierTrajectory& task1() const { return task1_; }
  const LemniscateTrajectory& task2() const { return task2_; }
  const StudyOptions& options() const { return options_; }

 private:
  FourierTrajectory task1_;
  LemniscateTrajectory task2_;
  StudyOptions options_;
};

}  // namespace rclrc
