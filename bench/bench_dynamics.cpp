// Rigid-body dynamics: rclrc against Orocos KDL and MuJoCo on the same states, in the same run.
// Each benchmark is one call per iteration, cycling through benchStates(robot). Peers check once, before
// timing, that they compute the same quantity as rclrc (else the benchmark reports an error).
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <stdexcept>
#include <string>

#include "bench_common.hpp"
#include "kdl_chain.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"
#include "rclrc/simulation/mujoco_plant.hpp"

namespace {

using namespace rclrc;
using namespace rclrc::bench;

void BM_RNEA(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  Data data(model);
  runCycled(state, [&](int k) {
    benchmark::DoNotOptimize(rnea(model, data, s.q[k], s.qd[k], s.qd[k], s.qdd[k]).data());
    benchmark::ClobberMemory();
  });
}

void BM_MassMatrix(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  Data data(model);
  runCycled(state, [&](int k) {
    benchmark::DoNotOptimize(crba(model, data, s.q[k]).data());
    benchmark::ClobberMemory();
  });
}

void BM_ForwardDynamics(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  Data data(model);
  runCycled(state, [&](int k) {
    benchmark::DoNotOptimize(forwardDynamics(model, data, s.q[k], s.qd[k], s.tau[k]).data());
    benchmark::ClobberMemory();
  });
}

void BM_ForwardDynamicsAba(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  Data data(model);
  runCycled(state, [&](int k) {
    benchmark::DoNotOptimize(forwardDynamicsAba(model, data, s.q[k], s.qd[k], s.tau[k]).data());
    benchmark::ClobberMemory();
  });
}

void BM_KDL_RNE(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  const KDL::Chain chain = toKdlChain(model);
  KDL::ChainIdSolver_RNE solver(chain, toKdl(model.gravity));
  const std::vector<KDL::JntArray> q = toKdl(s.q), qd = toKdl(s.qd), qdd = toKdl(s.qdd);
  const KDL::Wrenches f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero());
  KDL::JntArray tau(chain.getNrOfJoints());
  Data data(model);
  if (solver.CartToJnt(q[0], qd[0], qdd[0], f_ext, tau) != 0 ||
      scaledError(tau.data, rnea(model, data, s.q[0], s.qd[0], s.qd[0], s.qdd[0])) > kAgreeTol) {
    state.SkipWithError("KDL RNE disagrees with rclrc::rnea");
    return;
  }
  runCycled(state, [&](int k) {
    solver.CartToJnt(q[k], qd[k], qdd[k], f_ext, tau);
    benchmark::DoNotOptimize(tau.data.data());
    benchmark::ClobberMemory();
  });
}

void BM_KDL_MassMatrix(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  const KDL::Chain chain = toKdlChain(model);
  KDL::ChainDynParam solver(chain, toKdl(model.gravity));
  const std::vector<KDL::JntArray> q = toKdl(s.q);
  KDL::JntSpaceInertiaMatrix M(chain.getNrOfJoints());
  Data data(model);
  const MatrixX& M_ref = crba(model, data, s.q[0]);
  if (solver.JntToMass(q[0], M) != 0 || (M.data - M_ref).cwiseAbs().maxCoeff() > kAgreeTol) {
    state.SkipWithError("KDL JntToMass disagrees with rclrc::crba");
    return;
  }
  runCycled(state, [&](int k) {
    solver.JntToMass(q[k], M);
    benchmark::DoNotOptimize(M.data.data());
    benchmark::ClobberMemory();
  });
}

void BM_MuJoCo_Inverse(benchmark::State& state, const char* robot) {
  const Model& model = benchModel(robot);
  const States& s = benchStates(robot);
  MjModelPtr m;
  try {
    m = compileMjcf(toMjcf(model));
  } catch (const std::runtime_error& e) {
    state.SkipWithError(e.what());
    return;
  }
  const MjDataPtr d(mj_makeData(m.get()));
  const int n = model.dof();
  auto solve = [&](int k) {
    mju_copy(d->qpos, s.q[k].data(), n);
    mju_copy(d->qvel, s.qd[k].data(), n);
    mju_copy(d->qacc, s.qdd[k].data(), n);
    mj_inverse(m.get(), d.get());
  };
  solve(0);
  Data data(model);
  if (m->nv != n || scaledError(Eigen::Map<const VectorX>(d->qfrc_inverse, n),
                                rnea(model, data, s.q[0], s.qd[0], s.qd[0], s.qdd[0])) > kAgreeTol) {
    state.SkipWithError("mj_inverse disagrees with rclrc::rnea");
    return;
  }
  runCycled(state, [&](int k) {
    solve(k);
    benchmark::DoNotOptimize(d->qfrc_inverse);
    benchmark::ClobberMemory();
  });
}

}  // namespace

BENCHMARK_CAPTURE(BM_RNEA, panda, "panda");
BENCHMARK_CAPTURE(BM_MassMatrix, panda, "panda");
BENCHMARK_CAPTURE(BM_ForwardDynamics, panda, "panda");
BENCHMARK_CAPTURE(BM_ForwardDynamicsAba, panda, "panda");
BENCHMARK_CAPTURE(BM_KDL_RNE, panda, "panda");
BENCHMARK_CAPTURE(BM_KDL_MassMatrix, panda, "panda");
BENCHMARK_CAPTURE(BM_MuJoCo_Inverse, panda, "panda");
