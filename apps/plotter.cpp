#include "plotter.hpp"

#include <filesystem>
#include <stdexcept>
#include <vector>

namespace rclrc_cli {

std::string findScript(const std::string& name) {
  for (const std::string& p : {std::string(RCLRC_SOURCE_DIR) + "/scripts/" + name, std::string(RCLRC_DATA_DIR) + "/" + name})
    if (std::filesystem::exists(p)) return p;
  return "";
}

Plotter startPlotter(const std::string& script_name, const std::string& out) {
  Plotter p{findScript(script_name), "", nullptr};
  if (p.script.empty()) return p;
  try {
    p.child = std::make_unique<GatedProcess>(std::vector<std::string>{"/usr/bin/python3", p.script, "--wait", out});
  } catch (const std::runtime_error& e) {  // no shell: --out is one argument
    p.error = e.what();
  }
  return p;
}

}  // namespace rclrc_cli
