#pragma once
// MuJoCo 2.2 as a second, independent plant: the model exported by toMjcf (diaginertia + quat, no contacts,
// armature or damping), MuJoCo's own forward dynamics and its RK4 integrator with dt/substeps, the torque
// held as qfrc_applied. Friction F(q̇) = f_v q̇ + f_c s(q̇) + f_o (the model's Coulomb shape) enters as a
// passive force through mjcb_passive, evaluated at every RK4 stage like rclrc's Simulator does.
#include <memory>
#include <string>

#include "rclrc/simulation/simulator.hpp"

struct mjModel_;
struct mjData_;

namespace rclrc {

/// Owning handles of MuJoCo's mjModel / mjData (mj_deleteModel / mj_deleteData).
struct MjDeleter {
  void operator()(mjModel_* m) const;
  void operator()(mjData_* d) const;
};
using MjModelPtr = std::unique_ptr<mjModel_, MjDeleter>;
using MjDataPtr = std::unique_ptr<mjData_, MjDeleter>;

/// Compiles MJCF text (e.g. toMjcf's) with MuJoCo from memory, through a virtual file system (no temporary
/// files). Throws std::runtime_error with MuJoCo's message when it rejects the text.
MjModelPtr compileMjcf(const std::string& xml);

class MujocoPlant final : public Plant {
 public:
  /// Throws std::runtime_error when MuJoCo cannot compile the exported model (its message included).
  explicit MujocoPlant(Model model, const SimulatorOptions& options = {});
  ~MujocoPlant() override;

 private:
  void advance(const VectorX& tau) noexcept override;
  void onReset() override;
  MjModelPtr m_;
  MjDataPtr d_;
};

}  // namespace rclrc
