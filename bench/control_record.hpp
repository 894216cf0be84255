#pragma once
// The closed-loop record the control-step benchmarks replay (bench_control.cpp) and the steady-state profile
// driver (step_profile.cpp): a simulated Panda run with the controller's structure (smooth Coulomb plant),
// recorded once per controller kind and length. A fresh controller fed the record reproduces it exactly.
#include <vector>

#include "rclrc/control/controller.hpp"

namespace rclrc::bench {

constexpr double kDt = 1e-3;

struct Record {
  std::vector<VectorX> q, qd, q_d, qd_d, qdd_d;
};

/// The Panda with f_c tanh(q̇/0.01), built once.
const Model& smoothPanda();
/// The paper's defaults for a kind on smoothPanda(), or with RCLRC_BENCH_CONFIG=FILE that controller YAML over
/// them (the kind kept): the cost of a configuration's step (docs/speed.md).
ControllerConfig benchConfig(ControllerKind kind);
/// The first `steps` periods of the closed-loop run of `kind` (multi-sine reference); cached per (kind, steps).
const Record& record(ControllerKind kind, int steps);

}  // namespace rclrc::bench
