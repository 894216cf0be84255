#pragma once
// Private to the library: the one YAML document of a model or controller file.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "rclrc/model/loaders.hpp"

namespace rclrc::detail {

/// The single document of `text` (a null node when empty). YAML::Load would read the first document and
/// silently ignore a second ("---") one; here that is a LoadError "<source>: document: ...".
inline YAML::Node loadSingleYamlDocument(const std::string& text, const std::string& source) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw LoadError(source + ": invalid YAML: " + e.what());
  }
  if (docs.size() > 1) throw LoadError(source + ": document: a second YAML document (one expected)");
  return docs.empty() ? YAML::Node() : docs[0];
}

}  // namespace rclrc::detail
