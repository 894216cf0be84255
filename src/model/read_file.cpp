#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "rclrc/model/loaders.hpp"

namespace rclrc {

std::string readTextFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw LoadError(path + ": cannot read file (is a directory)");
  std::ifstream in(path);
  if (!in) throw LoadError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw LoadError(path + ": cannot read file");
  return ss.str();
}

}  // namespace rclrc
