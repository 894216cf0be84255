// Online-learning replay over a log (identification/replay.hpp).
#include "rclrc/identification/replay.hpp"

#include <chrono>
#include <stdexcept>

namespace rclrc {

ReplayResult replayLog(const Model& model, const JointLog& log, const ControllerConfig& config,
                       const IdentificationOptions& o, const ReplayObserver& observer) {
  const auto c0 = std::chrono::steady_clock::now();
  if (log.dof() != model.dof())
    throw std::invalid_argument(log.source + ": the log has " + std::to_string(log.dof()) + " joints, the robot " +
                                model.name + " " + std::to_string(model.dof()));
  const LogSplit split = splitLog(log, o);
  AdaptiveController ctrl(model, config);
  const UniformLog u = resampleJointLog(log, config.dt);
  const int n = model.dof();
  VectorX q(n), qd(n), tau(n);
  ReplayResult r;
  const double t5 = split.train.begin + 5.0, t10 = split.train.begin + 10.0;
  for (int i = 0; i < u.samples(); ++i) {
    const double t = u.time(i);
    if (t >= split.train.end) break;
    q = u.q.row(i).transpose();
    qd = u.qd.row(i).transpose();
    heldTorque(u.tau, i, o.tau_hold, tau);
    const bool learning = split.train.contains(t);
    const Status st = ctrl.learn({q, qd}, tau,
                                 learning ? AdaptiveController::LearnMode::Full
                                          : AdaptiveController::LearnMode::FiltersOnly);
    if (st != Status::Ok)
      throw std::invalid_argument(log.source + ": replay step at t = " + std::to_string(t) + " s: " + toString(st));
    if (!learning) continue;
    if (r.steps == 0) r.t_begin = t;
    ++r.steps;
    r.t_end = t;
    if (r.W_5.size() == 0 && t >= t5) r.W_5 = ctrl.estimate();
    if (r.W_10.size() == 0 && t >= t10) r.W_10 = ctrl.estimate();
    if (observer) observer(t, ctrl);
  }
  if (r.steps == 0) throw std::invalid_argument(log.source + ": replay: no sample in the training range");
  r.W_end = ctrl.estimate();
  r.selections = ctrl.memory().selectionVersion();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  return r;
}

}  // namespace rclrc
