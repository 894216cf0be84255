#pragma once
// Model loaders. Every load error throws rclrc::LoadError whose message names the file, the field or element
// (e.g. "joints[1].mass") and the reason.
#include <stdexcept>
#include <string>

#include "rclrc/model/model.hpp"

namespace rclrc {

class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Modified-DH (Craig) YAML file (schema in docs/notation.md and README).
Model loadDhYaml(const std::string& path);
/// Same schema from a YAML string; `source` names it in error messages.
Model parseDhYaml(const std::string& yaml_text, const std::string& source = "<string>");

/// URDF through urdfdom: the chain from link `root` down to link `tip`. Fixed joints are merged into their
/// parent link; frame i is the child link frame of the i-th moving joint. A fixed tail after the last moving
/// joint becomes the flange.
Model loadUrdf(const std::string& path, const std::string& root, const std::string& tip);
Model parseUrdf(const std::string& urdf_text, const std::string& root, const std::string& tip,
                const std::string& source = "<string>");

/// MJCF export for MuJoCo (diaginertia + quat, no armature, damping or contacts). Friction is not exported.
std::string toMjcf(const Model& model);

}  // namespace rclrc
