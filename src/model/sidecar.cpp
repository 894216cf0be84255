// Sidecar YAML beside a URDF (what URDF lacks: home, root/tip, friction, armature, acceleration limits,
// gravity, study gains), the built-in robots and loadRobot(name or file).
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "builtin_models_text.hpp"
#include "rclrc/model/loaders.hpp"
#include "yaml_reader.hpp"

namespace rclrc {
namespace {

using detail::Reader;

/// A number (the same for every joint) or a list of n numbers.
VectorX perJoint(const Reader& rd, const YAML::Node& node, const std::string& field, int n) {
  if (node.IsScalar()) return VectorX::Constant(n, rd.number(node, field));
  return rd.vector(node, field, n);
}

YAML::Node loadYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw LoadError(source + ": invalid YAML: " + e.what());
  }
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Model parseSidecarImpl(const YAML::Node& root, const std::string& urdf_text, const std::string& source,
                       const std::string& urdf_source) {
  const Reader rd(source);
  rd.onlyKeys(root, "",
              {"urdf", "name", "root", "tip", "gravity", "home", "friction", "armature", "limits", "controller"});
  const std::string root_link = rd.textOr(root, "root", "root", "");
  const std::string tip_link = rd.textOr(root, "tip", "tip", "");
  Model model = parseUrdf(urdf_text, root_link, tip_link, urdf_source);
  const int n = model.dof();
  model.name = rd.textOr(root, "name", "name", model.name);
  if (root["gravity"]) model.gravity = rd.vector(root["gravity"], "gravity", 3);
  if (root["home"]) model.home = rd.vector(root["home"], "home", n);
  if (const YAML::Node fr = root["friction"]) {
    rd.onlyKeys(fr, "friction", {"viscous", "coulomb", "offset", "coulomb_smoothing"});
    // Given entries replace the URDF's <dynamics damping friction>.
    if (fr["viscous"]) model.friction.viscous = perJoint(rd, fr["viscous"], "friction.viscous", n);
    if (fr["coulomb"]) model.friction.coulomb = perJoint(rd, fr["coulomb"], "friction.coulomb", n);
    if (fr["offset"]) model.friction.offset = perJoint(rd, fr["offset"], "friction.offset", n);
    if (fr["coulomb_smoothing"]) {
      model.friction.smoothing = perJoint(rd, fr["coulomb_smoothing"], "friction.coulomb_smoothing", n);
      if (model.friction.smoothing.minCoeff() < 0.0) rd.fail("friction.coulomb_smoothing", "must be >= 0");
    }
  }
  if (root["armature"]) {
    model.armature = perJoint(rd, root["armature"], "armature", n);
    if (model.armature.minCoeff() < 0.0) rd.fail("armature", "must be >= 0");
  }
  if (const YAML::Node li = root["limits"]) {
    rd.onlyKeys(li, "limits", {"qdd_max"});
    if (li["qdd_max"]) {
      if (!model.limits.hasPosition()) rd.fail("limits.qdd_max", "the URDF gives no <limit> to extend");
      model.limits.qdd_max = perJoint(rd, li["qdd_max"], "limits.qdd_max", n);
      if (!(model.limits.qdd_max.minCoeff() > 0.0)) rd.fail("limits.qdd_max", "must be > 0");
    }
  }
  if (const YAML::Node c = root["controller"]) {
    if (!c.IsMap()) rd.fail("controller", "expected a mapping (the controller configuration schema)");
    YAML::Emitter out;
    out << c;
    model.controller_yaml = out.c_str();
  }
  return detail::finalizeLoaded(std::move(model), source);
}

}  // namespace

Model parseSidecar(const std::string& yaml_text, const std::string& urdf_text, const std::string& source,
                   const std::string& urdf_source) {
  const YAML::Node root = loadYaml(yaml_text, source);
  if (!root || !root.IsMap()) throw LoadError(source + ": document: expected a mapping");
  try {
    return parseSidecarImpl(root, urdf_text, source, urdf_source);
  } catch (const YAML::Exception& e) {
    throw LoadError(source + ": " + e.what());
  }
}

Model loadSidecar(const std::string& path) {
  const std::string text = readTextFile(path);
  const YAML::Node root = loadYaml(text, path);
  if (!root || !root.IsMap() || !root["urdf"]) throw LoadError(path + ": urdf: missing (path of the URDF file)");
  const Reader rd(path);
  std::filesystem::path urdf = rd.text(root["urdf"], "urdf");
  if (urdf.is_relative()) urdf = std::filesystem::path(path).parent_path() / urdf;
  return parseSidecar(text, readTextFile(urdf.string()), path, urdf.string());
}

const std::vector<std::string>& builtinRobotNames() {
  static const std::vector<std::string> names{"panda", "ur5e", "iiwa14", "gen3"};
  return names;
}

Model Model::fromName(const std::string& name) {
  if (name == "panda") return panda();
  for (const BuiltinRobotText& r : kBuiltinRobots)
    if (name == r.name)
      return parseSidecar(r.sidecar, r.urdf, "<built-in " + name + ".yaml>", "<built-in " + name + ".urdf>");
  std::string list;
  for (const auto& k : builtinRobotNames()) list += (list.empty() ? "" : ", ") + k;
  throw LoadError("robot '" + name + "': not a built-in robot (built-in: " + list +
                  "; or give a .urdf or .yaml file)");
}

Model loadRobot(const std::string& name_or_path) {
  const std::string& s = name_or_path;
  if (endsWith(s, ".urdf")) {
    // FILE.yaml beside FILE.urdf is its sidecar.
    const std::string side = s.substr(0, s.size() - 5) + ".yaml";
    if (std::filesystem::is_regular_file(side)) return loadSidecar(side);
    return loadUrdf(s);
  }
  if (endsWith(s, ".yaml") || endsWith(s, ".yml")) {
    const YAML::Node root = loadYaml(readTextFile(s), s);
    if (root && root.IsMap() && root["urdf"]) return loadSidecar(s);
    return loadDhYaml(s);
  }
  return Model::fromName(s);
}

}  // namespace rclrc
