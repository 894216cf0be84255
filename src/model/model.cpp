#include "rclrc/model/model.hpp"

#include <cmath>
#include <stdexcept>

#include "rclrc/model/loaders.hpp"
#include "panda_model_text.hpp"

namespace rclrc {

VectorX Model::linkParameters() const {
  VectorX W(numLinkParameters());
  for (int i = 0; i < dof(); ++i) W.segment<kParamsPerLink>(kParamsPerLink * i) = joints[i].W;
  return W;
}

VectorX Model::inertialParameters() const {
  VectorX W(numInertialParameters());
  W.head(numLinkParameters()) = linkParameters();
  W.tail(numArmatureParameters()) = armature.head(numArmatureParameters());
  return W;
}

void Model::setLinkParameters(const VectorX& W) {
  if (W.size() != numLinkParameters())
    throw std::invalid_argument("setLinkParameters: expected " + std::to_string(numLinkParameters()) + ", got " +
                                std::to_string(W.size()));
  for (int i = 0; i < dof(); ++i) joints[i].W = W.segment<kParamsPerLink>(kParamsPerLink * i);
}

VectorX Model::frictionParameters() const {
  const int n = dof();
  VectorX W(3 * n);
  W << friction.viscous, friction.coulomb, friction.offset;
  return W;
}

void Model::setFrictionParameters(const VectorX& W) {
  const int n = dof();
  if (W.size() != 3 * n)
    throw std::invalid_argument("setFrictionParameters: expected " + std::to_string(3 * n) + ", got " +
                                std::to_string(W.size()));
  friction.viscous = W.segment(0, n);
  friction.coulomb = W.segment(n, n);
  friction.offset = W.segment(2 * n, n);
}

void Model::finalize() {
  const int n = dof();
  if (n == 0) throw std::invalid_argument("model '" + name + "' has no moving joints");
  auto fill = [n](VectorX& v, const char* what) {
    if (v.size() == 0) v = VectorX::Zero(n);
    if (v.size() != n)
      throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(n) + " entries, got " +
                                  std::to_string(v.size()));
  };
  fill(friction.viscous, "friction.viscous");
  fill(friction.coulomb, "friction.coulomb");
  fill(friction.offset, "friction.offset");
  fill(friction.smoothing, "friction.smoothing");
  if (friction.stribeck.size() != 0 && friction.stribeck.size() != n)
    throw std::invalid_argument("friction.stribeck: expected " + std::to_string(n) + " entries");
  if (friction.stribeck.size() != 0 && !(friction.stribeck_velocity > 0.0))
    throw std::invalid_argument("friction.stribeck_velocity: must be > 0");
  fill(home, "home");
  fill(armature, "armature");
  for (int i = 0; i < n; ++i)
    if (!(armature[i] >= 0.0) || !std::isfinite(armature[i]))
      throw std::invalid_argument("armature[" + std::to_string(i) + "]: must be a finite number >= 0");
  for (auto* v : {&limits.q_min, &limits.q_max, &limits.qd_max, &limits.qdd_max, &limits.tau_max})
    if (v->size() != 0 && v->size() != n) throw std::invalid_argument("limits: expected " + std::to_string(n) + " entries");
  if (link_names.empty())
    for (int i = 0; i < n; ++i) link_names.push_back("link" + std::to_string(i + 1));
  for (int i = 0; i < n; ++i) {
    if (joints[i].name.empty()) joints[i].name = "joint" + std::to_string(i + 1);
    const double an = joints[i].axis.norm();
    if (!(an > 0.5)) throw std::invalid_argument("joint " + joints[i].name + ": zero axis");
    joints[i].axis /= an;
  }
}

Model Model::panda() { return parseDhYaml(kPandaModelYaml, "<built-in panda>"); }

}  // namespace rclrc
