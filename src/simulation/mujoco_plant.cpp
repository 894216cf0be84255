#include "rclrc/simulation/mujoco_plant.hpp"

#include <mujoco/mujoco.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "rclrc/model/loaders.hpp"

namespace rclrc {
namespace {

// The plant being stepped on this thread: mjcb_passive is one global hook, so each thread names its own plant
// (one plant per thread at a time; the study runs one controller and its plant per thread).
thread_local const Model* t_friction_model = nullptr;
thread_local const mjModel* t_mj_model = nullptr;

void passiveFriction(const mjModel* m, mjData* d) {
  const Model* model = t_friction_model;
  if (!model || m != t_mj_model) return;
  for (int j = 0; j < model->dof(); ++j) d->qfrc_passive[j] -= model->jointFriction(j, d->qvel[j]);
}

}  // namespace

void MjDeleter::operator()(mjModel_* m) const {
  mj_deleteModel(m);
}
void MjDeleter::operator()(mjData_* d) const {
  mj_deleteData(d);
}

MjModelPtr compileMjcf(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  const char* name = "rclrc_model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("compileMjcf: cannot create the virtual MJCF file");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], xml.data(), xml.size());
  char err[1000] = "";
  MjModelPtr m(mj_loadXML(name, vfs.get(), err, sizeof err));
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("compileMjcf: MuJoCo rejected the model: ") + err);
  return m;
}

MujocoPlant::MujocoPlant(Model model, const SimulatorOptions& options) : Plant(std::move(model), options) {
  m_ = compileMjcf(toMjcf(model_));
  if (m_->nq != model_.dof() || m_->nv != model_.dof())
    throw std::runtime_error("MujocoPlant: the exported model has " + std::to_string(m_->nv) +
                             " DoF, expected " + std::to_string(model_.dof()));
  m_->opt.timestep = options_.dt / options_.substeps;
  m_->opt.integrator = mjINT_RK4;
  d_.reset(mj_makeData(m_.get()));
  mjcb_passive = passiveFriction;  // idempotent; a no-op for MuJoCo models that are not a MujocoPlant's
  onReset();
}

MujocoPlant::~MujocoPlant() = default;

void MujocoPlant::onReset() {
  mj_resetData(m_.get(), d_.get());
  for (int j = 0; j < model_.dof(); ++j) {
    d_->qpos[j] = q_[j];
    d_->qvel[j] = qd_[j];
  }
  mj_forward(m_.get(), d_.get());
}

void MujocoPlant::advance(const VectorX& tau) noexcept {
  const int n = model_.dof();
  for (int j = 0; j < n; ++j) d_->qfrc_applied[j] = tau[j];
  t_friction_model = &model_;
  t_mj_model = m_.get();
  for (int s = 0; s < options_.substeps; ++s) mj_step(m_.get(), d_.get());
  t_friction_model = nullptr;
  t_mj_model = nullptr;
  for (int j = 0; j < n; ++j) {
    q_[j] = d_->qpos[j];
    qd_[j] = d_->qvel[j];
  }
}

}  // namespace rclrc
