#include "rclrc/trajectories/study.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "rclrc/trajectories/common.hpp"

namespace rclrc {

namespace {

void checkSchedule(const FourierTrajectory& task1, const StudyOptions& options) {
  if (!(task1.duration() <= options.transition_start) || options.transition_duration < 0.0 ||
      !(options.transition_start + options.transition_duration <= options.task2_start))
    throw std::invalid_argument(
        "StudyTrajectory: need Task 1 end <= transition_start and transition end <= task2_start");
}

}  // namespace

StudyTrajectory::StudyTrajectory(const Model& model, FourierTrajectory task1,
                                 const LemniscateOptions& task2_options, const StudyOptions& options)
    : task1_(std::move(task1)), options_(options) {
  if (task1_.dof() != model.dof())
    throw std::invalid_argument("StudyTrajectory: Task 1 has " + std::to_string(task1_.dof()) +
                                " joints, expected " + std::to_string(model.dof()));
  checkSchedule(task1_, options_);
  task2_ = LemniscateTrajectory(model, task2_options);
}

StudyTrajectory::StudyTrajectory(FourierTrajectory task1, LemniscateTrajectory task2, const StudyOptions& options)
    : task1_(std::move(task1)), task2_(std::move(task2)), options_(options) {
  if (task1_.dof() != static_cast<int>(task2_.startPosture().size()))
    throw std::invalid_argument("StudyTrajectory: Task 1 has " + std::to_string(task1_.dof()) +
                                " joints, Task 2 " + std::to_string(task2_.startPosture().size()));
  checkSchedule(task1_, options_);
}

void StudyTrajectory::evaluate(double t, VectorX& q, VectorX& qd, VectorX& qdd) const noexcept {
  const double ta = options_.transition_start, Ttr = options_.transition_duration;
  if (t < task1_.duration()) {
    task1_.evaluate(t, q, qd, qdd);
  } else if (t < options_.task2_start) {
    // Hold, transition, hold: q = q_a + s(u)(q_b - q_a) with the quintic smoothstep.
    const Smoothstep s = Ttr > 0.0 ? smoothstep5((t - ta) / Ttr) : Smoothstep{t >= ta ? 1.0 : 0.0, 0.0, 0.0};
    const VectorX& qa = task1_.rest();
    const VectorX& qb = task2_.startPosture();
    q = qa + s.s * (qb - qa);
    qd = (Ttr > 0.0 ? s.ds / Ttr : 0.0) * (qb - qa);
    qdd = (Ttr > 0.0 ? s.dds / (Ttr * Ttr) : 0.0) * (qb - qa);
  } else {
    task2_.evaluate(t - options_.task2_start, q, qd, qdd);
  }
}

}  // namespace rclrc
