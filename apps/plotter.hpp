#pragma once
// The CLI's figure scripts (scripts/plot_*.py): where they are, and their matplotlib child started early.
#include <memory>
#include <string>

#include "run_process.hpp"

namespace rclrc_cli {

/// The path of scripts/NAME in the source tree, else of the installed copy; "" when neither exists.
std::string findScript(const std::string& name);

/// A figure script's child started without a shell before the work (`/usr/bin/python3 SCRIPT --wait OUT`), so
/// that its imports run beside it (issue #12); it draws on child->release(), and is ended unstarted when this
/// is destroyed first (the command failed). script is "" when the script was not found; child is null then, or
/// when it could not be started (error says why).
struct Plotter {
  std::string script, error;
  std::unique_ptr<GatedProcess> child;
};
Plotter startPlotter(const std::string& script_name, const std::string& out);

}  // namespace rclrc_cli
