// Modified-DH (Craig) YAML loader: ^{i-1}T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i + offset_i)
// TransZ(d_i).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "rclrc/model/loaders.hpp"
#include "yaml_reader.hpp"
#include "../yaml_document.hpp"

namespace rclrc {
using detail::Reader;
namespace {

Transform dhTree(double a, double alpha, double d, double offset) {
  // Pose of the pre-joint frame in frame i-1: RotX(alpha) TransX(a) RotZ(offset) TransZ(d).
  const Mat3 R = rotX(alpha) * rotZ(offset);
  const Vec3 p = Vec3(a, 0.0, 0.0) + rotX(alpha) * Vec3(0.0, 0.0, d);
  return Transform::fromPose(R, p);
}

}  // namespace

namespace {

Model parseDhYamlImpl(const std::string& text, const std::string& source) {
  const Reader rd(source);
  const YAML::Node root = detail::loadSingleYamlDocument(text, source);
  if (!root || !root.IsMap()) rd.fail("document", "expected a mapping with a 'joints' list");
  rd.onlyKeys(root, "", {"name", "gravity", "joints", "flange", "home"});

  Model model;
  model.name = rd.textOr(root, "name", "name", "robot");
  if (root["gravity"]) model.gravity = rd.vector(root["gravity"], "gravity", 3);

  const YAML::Node joints = root["joints"];
  if (!joints) rd.fail("joints", "missing");
  if (!joints.IsSequence() || joints.size() == 0) rd.fail("joints", "expected a non-empty list");
  const int n = static_cast<int>(joints.size());
  const double inf = std::numeric_limits<double>::infinity();
  VectorX fv = VectorX::Zero(n), fc = VectorX::Zero(n), fo = VectorX::Zero(n), eps = VectorX::Zero(n);
  VectorX qmin = VectorX::Constant(n, -inf), qmax = VectorX::Constant(n, inf),
          qdmax = VectorX::Constant(n, inf), qddmax = VectorX::Constant(n, inf),
          taumax = VectorX::Constant(n, inf);
  bool any_limits = false;

  for (int i = 0; i < n; ++i) {
    const YAML::Node j = joints[i];
    const std::string f = "joints[" + std::to_string(i) + "]";
    rd.onlyKeys(
        j, f, {"name", "a", "alpha", "d", "offset", "type", "mass", "com", "inertia", "friction", "limits"});
    Joint joint;
    joint.name = rd.textOr(j, "name", f + ".name", "joint" + std::to_string(i + 1));
    const double a = rd.number(j["a"], f + ".a");
    const double alpha = rd.number(j["alpha"], f + ".alpha");
    const double d = rd.number(j["d"], f + ".d");
    const double offset = rd.numberOr(j, "offset", f + ".offset", 0.0);
    if (j["type"]) {
      const std::string t = rd.text(j["type"], f + ".type");
      if (t == "revolute")
        joint.type = JointType::Revolute;
      else if (t == "prismatic")
        joint.type = JointType::Prismatic;
      else
        rd.fail(f + ".type", "unsupported joint type '" + t + "' (expected revolute or prismatic)");
    }
    joint.X_tree = dhTree(a, alpha, d, offset);
    joint.axis = Vec3::UnitZ();

    RigidBodyInertia body;
    body.mass = rd.number(j["mass"], f + ".mass");
    body.com = rd.vector(j["com"], f + ".com", 3);
    body.inertia_com = RigidBodyInertia::inertiaFromEntries(rd.vector(j["inertia"], f + ".inertia", 6));
    std::string why;
    if (!body.isPhysicallyValid(&why)) rd.fail(body.mass > 0.0 ? f + ".inertia" : f + ".mass", why);
    joint.W = body.toParameters();

    if (const YAML::Node fr = j["friction"]) {
      rd.onlyKeys(fr, f + ".friction", {"viscous", "coulomb", "offset", "coulomb_smoothing"});
      fv[i] = rd.numberOr(fr, "viscous", f + ".friction.viscous", 0.0);
      fc[i] = rd.numberOr(fr, "coulomb", f + ".friction.coulomb", 0.0);
      fo[i] = rd.numberOr(fr, "offset", f + ".friction.offset", 0.0);
      eps[i] = rd.numberOr(fr, "coulomb_smoothing", f + ".friction.coulomb_smoothing", 0.0);
      if (eps[i] < 0.0) rd.fail(f + ".friction.coulomb_smoothing", "must be >= 0");
    }
    if (const YAML::Node li = j["limits"]) {
      rd.onlyKeys(li, f + ".limits", {"q_min", "q_max", "qd_max", "qdd_max", "tau_max"});
      any_limits = true;
      qmin[i] = rd.numberOr(li, "q_min", f + ".limits.q_min", -inf);
      qmax[i] = rd.numberOr(li, "q_max", f + ".limits.q_max", inf);
      qdmax[i] = rd.numberOr(li, "qd_max", f + ".limits.qd_max", inf);
      qddmax[i] = rd.numberOr(li, "qdd_max", f + ".limits.qdd_max", inf);
      taumax[i] = rd.numberOr(li, "tau_max", f + ".limits.tau_max", inf);
      if (!(qmin[i] < qmax[i])) rd.fail(f + ".limits", "q_min must be below q_max");
      for (auto [v, k] : {std::pair{qdmax[i], "qd_max"}, {qddmax[i], "qdd_max"}, {taumax[i], "tau_max"}})
        if (!(v > 0.0)) rd.fail(f + ".limits." + k, "must be > 0");
    }
    model.joints.push_back(joint);
    model.link_names.push_back("link" + std::to_string(i + 1));
  }
  model.friction.viscous = fv;
  model.friction.coulomb = fc;
  model.friction.offset = fo;
  model.friction.smoothing = eps;
  if (any_limits) model.limits = {qmin, qmax, qdmax, qddmax, taumax};

  if (const YAML::Node fl = root["flange"]) {
    rd.onlyKeys(fl, "flange", {"a", "alpha", "d", "theta"});
    model.X_flange =
        dhTree(rd.numberOr(fl, "a", "flange.a", 0.0), rd.numberOr(fl, "alpha", "flange.alpha", 0.0),
               rd.numberOr(fl, "d", "flange.d", 0.0), rd.numberOr(fl, "theta", "flange.theta", 0.0));
  }
  if (root["home"]) model.home = rd.vector(root["home"], "home", n);
  return detail::finalizeLoaded(std::move(model), source);
}

}  // namespace

Model parseDhYaml(const std::string& text, const std::string& source) {
  try {
    return parseDhYamlImpl(text, source);
  } catch (const YAML::Exception& e) {
    // Safety net: no yaml-cpp exception leaves the loader without the source name.
    throw LoadError(source + ": " + e.what());
  }
}

Model loadDhYaml(const std::string& path) {
  return parseDhYaml(readTextFile(path), path);
}

}  // namespace rclrc
