#pragma once
// Online-learning replay: an adaptive controller's own learner (filtered regressor, excitation memory with
// data selection, semi-implicit law; AdaptiveController::learn) run open loop over a measured log, with the
// measured torque as the applied torque and the tracking term off (no reference is known).
//
// The log is resampled on the controller's period T by linear interpolation between the two neighbouring
// samples (so the replay looks at most one raw sample ahead); the torque over each period is held as
// options.tau_hold says. Before the training range the filters run alone (LearnMode::FiltersOnly); inside it
// every period is learned; the replay stops at its end.
#include <functional>

#include "rclrc/control/controller.hpp"
#include "rclrc/identification/identify.hpp"

namespace rclrc {

struct ReplayResult {
  /// Ŵ 5 s and 10 s into the training range and at its end (the first two empty if the range is shorter).
  VectorX W_5, W_10, W_end;
  double t_begin = 0.0, t_end = 0.0;  ///< first and last learned sample [s]
  long steps = 0;                     ///< periods learned
  std::int64_t selections = 0;        ///< new Θ_e selected
  double wall_s = 0.0;
};

/// Called after every learned period with its time and the controller (for records).
using ReplayObserver = std::function<void(double t, const AdaptiveController& controller)>;

/// Replays `log` through a controller built from `config` (rclrc or clrc; any adaptive kind works). Throws
/// std::invalid_argument for a log of another joint count, bad options, or a controller step that fails.
ReplayResult replayLog(const Model& model, const JointLog& log, const ControllerConfig& config,
                       const IdentificationOptions& options, const ReplayObserver& observer = {});

}  // namespace rclrc
