#include "control_record.hpp"

#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

#include "rclrc/simulation/simulator.hpp"

namespace rclrc::bench {

const Model& smoothPanda() {
  static const Model m = [] {
    Model p = Model::panda();
    p.friction.smoothing = VectorX::Constant(p.dof(), 0.01);
    p.finalize();
    return p;
  }();
  return m;
}

namespace {
void reference(const Model& model, double t, VectorX& q, VectorX& qd, VectorX& qdd) {
  for (int j = 0; j < model.dof(); ++j) {
    const double w1 = 0.9 + 0.31 * j, w2 = 2.3 + 0.17 * j, a1 = 0.5, a2 = 0.2;
    const double p1 = w1 * t + 0.4 * j, p2 = w2 * t + 1.1 * j;
    q[j] = model.home[j] + a1 * std::sin(p1) + a2 * std::sin(p2);
    qd[j] = a1 * w1 * std::cos(p1) + a2 * w2 * std::cos(p2);
    qdd[j] = -a1 * w1 * w1 * std::sin(p1) - a2 * w2 * w2 * std::sin(p2);
  }
}
}  // namespace

ControllerConfig benchConfig(ControllerKind kind) {
  const Model& m = smoothPanda();
  const int N = computeBaseParameters(m).m + 3 * m.dof();
  const ControllerConfig base = ControllerConfig::paperDefaults(m, N, kind);
  // RCLRC_BENCH_CONFIG: a controller YAML over the defaults, for its step's cost.
  const char* path = std::getenv("RCLRC_BENCH_CONFIG");
  if (!path || !*path) return base;
  ControllerConfig c = loadControllerConfig(path, m, N, &base);
  c.kind = kind;  // the benchmark's kind, whatever the file says
  return c;
}

const Record& record(ControllerKind kind, int steps) {
  static std::map<std::pair<ControllerKind, int>, Record> cache;
  auto it = cache.find({kind, steps});
  if (it != cache.end()) return it->second;
  const Model& m = smoothPanda();
  const int n = m.dof();
  AdaptiveController ctrl(m, benchConfig(kind));
  Simulator sim(m, SimulatorOptions{kDt, 5, 0.0, 0.0, 1});
  VectorX q_d(n), qd_d(n), qdd_d(n);
  reference(m, 0.0, q_d, qd_d, qdd_d);
  sim.reset(q_d, qd_d);
  Command cmd(n);
  Record r;
  for (int k = 0; k < steps; ++k) {
    reference(m, k * kDt, q_d, qd_d, qdd_d);
    r.q.push_back(sim.q());
    r.qd.push_back(sim.qd());
    r.q_d.push_back(q_d);
    r.qd_d.push_back(qd_d);
    r.qdd_d.push_back(qdd_d);
    ctrl.step(Measurement{sim.q(), sim.qd()}, Reference{q_d, qd_d, qdd_d}, cmd);
    sim.step(cmd.tau);
  }
  return cache.emplace(std::pair{kind, steps}, std::move(r)).first->second;
}

}  // namespace rclrc::bench
