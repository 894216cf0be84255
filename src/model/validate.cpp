// Checks of a loaded model (issue 13, item 9): a file whose every number is finite can still build a model
// whose parameters overflow (mass 1e308, com 1e200), or whose M(home) is singular (a massless last link).
#include <Eigen/Eigenvalues>
#include <cmath>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"

namespace rclrc {

void validateModel(const Model& model, const std::string& source,
                   const std::function<std::string(int)>& joint_field) {
  auto fail = [&](const std::string& field, const std::string& reason) {
    throw LoadError(source + ": " + field + ": " + reason);
  };
  auto joint = [&](int i) { return joint_field ? joint_field(i) : "joints[" + std::to_string(i) + "]"; };
  const int n = model.dof();
  if (n == 0) fail("joints", "no moving joint");
  if (!model.gravity.allFinite()) fail("gravity", "not finite");
  for (int i = 0; i < n; ++i) {
    const Joint& j = model.joints[i];
    if (!j.W.allFinite()) fail(joint(i), "inertial parameters overflow (m * com or the inertia is not finite)");
    if (!j.X_tree.E.allFinite() || !j.X_tree.r.allFinite()) fail(joint(i), "origin is not finite");
    if (!j.axis.allFinite()) fail(joint(i), "axis is not finite");
  }
  if (!model.X_flange.E.allFinite() || !model.X_flange.r.allFinite()) fail("flange", "not finite");
  const FrictionModel& fr = model.friction;
  // Signs are the loaders' business: identified DH friction can be slightly negative (the Panda's f_v6).
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(fr.viscous[i]) || !std::isfinite(fr.coulomb[i]) || !std::isfinite(fr.offset[i]))
      fail(joint(i), "friction is not finite");
  // Friction must dissipate: f_c >= 0, and a negative f_v (identified values can be slightly negative, the
  // Panda's f_v6 = -0.0132) only while f_v q̇ + f_c sign(q̇) keeps the sign of q̇ up to the velocity limit.
  for (int i = 0; i < n; ++i) {
    if (!(fr.coulomb[i] >= 0.0))
      fail(joint(i), "Coulomb friction must be >= 0, got " + std::to_string(fr.coulomb[i]));
    const double qd_max = model.limits.hasVelocity() ? model.limits.qd_max[i] : HUGE_VAL;
    if (fr.viscous[i] < 0.0 && !(fr.coulomb[i] + fr.viscous[i] * qd_max >= 0.0))
      fail(joint(i), "viscous friction " + std::to_string(fr.viscous[i]) +
                         " < 0 makes friction push the joint below its velocity limit (needs f_c + f_v qd_max "
                         ">= 0)");
  }
  if (!model.home.allFinite()) fail("home", "not finite");
  if (model.limits.hasPosition())
    for (int i = 0; i < n; ++i)
      if (!(model.home[i] >= model.limits.q_min[i] && model.home[i] <= model.limits.q_max[i]))
        fail("home[" + std::to_string(i) + "]", std::to_string(model.home[i]) + " is outside the limits of " +
                                                    joint(i) + " [" + std::to_string(model.limits.q_min[i]) +
                                                    ", " + std::to_string(model.limits.q_max[i]) + "]");
  Data data(model);
  const MatrixX& M = crba(model, data, model.home);
  if (!M.allFinite()) fail("M(home)", "not finite (the masses, inertias or lengths overflow)");
  for (int i = 0; i < n; ++i)
    if (!(M(i, i) > 0.0)) fail("M(home)", "singular: " + joint(i) + " moves no mass or inertia");
  // Positive definite with a condition number the dynamics can use (a massless link can leave a pivot at
  // rounding level instead of exactly 0).
  const VectorX ev = Eigen::SelfAdjointEigenSolver<MatrixX>(M, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(ev[0] > 1e-12 * ev[n - 1]))
    fail("M(home)", "not positive definite (eigenvalues " + std::to_string(ev[0]) + " .. " +
                        std::to_string(ev[n - 1]) + "): a moving joint carries no inertia");
  if (!gravityTorque(model, data, model.home).allFinite())
    fail("G(home)", "not finite (gravity or the masses overflow)");
}

}  // namespace rclrc
