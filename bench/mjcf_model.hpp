#pragma once
// MuJoCo peer of an rclrc Model for benchmarks: the MJCF of rclrc::toMjcf (bodies with inertials only, so
// that mj_inverse computes exactly the rigid-body inverse dynamics M q̈ + C q̇ + G), compiled from memory.
#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "rclrc/model/loaders.hpp"

namespace rclrc::bench {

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
