#pragma once
// MuJoCo peer of an rclrc Model for benchmarks. Uses rclrc::toMjcf when librclrc provides it; until then a
// bench-local writer (bodies with inertials only: no geoms, contacts disabled, no damping or armature), so
// that mj_inverse computes exactly the rigid-body inverse dynamics M q̈ + C q̇ + G.
#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>
#include <memory>
#include <sstream>
#include <string>

#include "rclrc/model/loaders.hpp"

namespace rclrc {
// Temporary guard (toMjcf is being written on another branch): a weak reference is null until it lands.
std::string toMjcf(const Model& model) __attribute__((weak));
}  // namespace rclrc

namespace rclrc::bench {

/// Bench-local MJCF of `model` (see file comment).
inline std::string benchLocalMjcf(const Model& model) {
  std::ostringstream o;
  o.precision(17);
  auto vec = [&o](const Vec3& v) -> std::ostringstream& {
    o << v.x() << ' ' << v.y() << ' ' << v.z();
    return o;
  };
  o << "<mujoco model=\"" << model.name << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option gravity=\"";
  vec(model.gravity) << "\"><flag contact=\"disable\"/></option>\n  <worldbody>\n";
  for (int i = 0; i < model.dof(); ++i) {
    const Joint& j = model.joints[i];
    const Eigen::Quaterniond qt(j.X_tree.rotation());
    const RigidBodyInertia b = RigidBodyInertia::fromParameters(j.W);
    // Principal axes computed here (Eigen, to round-off) rather than by MuJoCo's fullinertia decomposition,
    // whose iterative tolerance leaves ~1e-8 relative errors in M and C.
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(b.inertia_com);
    Mat3 axes = eig.eigenvectors();
    if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
    const Eigen::Quaterniond qi(axes);
    o << std::string(4 + 2 * static_cast<std::size_t>(i), ' ') << "<body name=\"" << model.link_names[i]
      << "\" pos=\"";
    vec(j.X_tree.translation()) << "\" quat=\"" << qt.w() << ' ' << qt.x() << ' ' << qt.y() << ' ' << qt.z()
                                << "\">\n";
    o << "<joint name=\"" << j.name << "\" type=\"" << (j.type == JointType::Revolute ? "hinge" : "slide")
      << "\" axis=\"";
    vec(j.axis) << "\"/>\n<inertial pos=\"";
    vec(b.com) << "\" mass=\"" << b.mass << "\" quat=\"" << qi.w() << ' ' << qi.x() << ' ' << qi.y() << ' '
               << qi.z() << "\" diaginertia=\"";
    vec(eig.eigenvalues()) << "\"/>\n";
  }
  for (int i = 0; i < model.dof(); ++i) o << "</body>";
  o << "\n  </worldbody>\n</mujoco>\n";
  return o.str();
}

/// True when the MJCF comes from rclrc::toMjcf.
inline bool haveRclrcToMjcf() {
  return &rclrc::toMjcf != nullptr;
}

/// MJCF for the benchmark: rclrc::toMjcf if linked, else benchLocalMjcf.
inline std::string benchMjcf(const Model& model) {
  return haveRclrcToMjcf() ? rclrc::toMjcf(model) : benchLocalMjcf(model);
}

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Compiles MJCF text through MuJoCo's virtual file system; on failure returns null and the reason in *error.
inline MjModelPtr loadMjcfString(const std::string& xml, std::string* error) {
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  const char* name = "rclrc_bench.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    *error = "mj_makeEmptyFileVFS failed";
    return nullptr;
  }
  const int idx = mj_findFileVFS(vfs.get(), name);
  xml.copy(static_cast<char*>(vfs->filedata[idx]), xml.size());
  char err[1000] = "";
  MjModelPtr m(mj_loadXML(name, vfs.get(), err, sizeof(err)));
  mj_deleteVFS(vfs.get());
  if (!m) *error = err;
  return m;
}

}  // namespace rclrc::bench
