#pragma once
// Internal: YAML field readers shared by the model-file loaders; every failure throws
// LoadError("<source>: <field>: <reason>").
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <string>

#include "rclrc/model/loaders.hpp"

namespace rclrc::detail {

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& reason) const {
    throw LoadError(source_ + ": " + field + ": " + reason);
  }

  double number(const YAML::Node& node, const std::string& field) const {
    if (!node) fail(field, "missing");
    if (!node.IsScalar()) fail(field, "expected a number");
    double x = 0.0;
    try {
      x = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(field, "expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(x)) fail(field, "must be finite, got '" + node.Scalar() + "'");
    return x;
  }

  double numberOr(const YAML::Node& parent, const char* key, const std::string& field,
                  double fallback) const {
    const YAML::Node n = parent[key];
    return n ? number(n, field) : fallback;
  }

  VectorX vector(const YAML::Node& node, const std::string& field, int size) const {
    if (!node) fail(field, "missing");
    if (!node.IsSequence()) fail(field, "expected a list of " + std::to_string(size) + " numbers");
    if (static_cast<int>(node.size()) != size)
      fail(field, "expected " + std::to_string(size) + " numbers, got " + std::to_string(node.size()));
    VectorX v(size);
    for (int i = 0; i < size; ++i) v[i] = number(node[i], field + "[" + std::to_string(i) + "]");
    return v;
  }

  std::string text(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(field, "expected a string");
    return node.Scalar();
  }

  std::string textOr(const YAML::Node& parent, const char* key, const std::string& field,
                     const std::string& fallback) const {
    const YAML::Node n = parent[key];
    return n ? text(n, field) : fallback;
  }

  /// Every key a known scalar, none repeated (yaml-cpp accepts duplicates; the spec forbids them).
  void onlyKeys(const YAML::Node& node, const std::string& field,
                const std::set<std::string>& allowed) const {
    if (!node.IsMap()) fail(field.empty() ? "document" : field, "expected a mapping");
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(field.empty() ? "document" : field, "keys must be plain names");
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) fail(field.empty() ? key : field + "." + key, "duplicate key");
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(field.empty() ? key : field + "." + key, "unknown key (expected one of: " + list + ")");
      }
    }
  }

 private:
  std::string source_;
};

/// Model::finalize with its std::invalid_argument turned into LoadError("<source>: ...").
inline Model finalizeLoaded(Model model, const std::string& source) {
  try {
    model.finalize();
  } catch (const std::invalid_argument& e) {
    throw LoadError(source + ": " + e.what());
  }
  validateModel(model, source);
  return model;
}

}  // namespace rclrc::detail
