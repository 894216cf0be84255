#pragma once
// Runs a program as a child process without a shell: no quoting, no word splitting, no injection through
// arguments built from user input (e.g. --out).
#include <string>
#include <vector>

namespace rclrc_cli {

/// Starts argv[0] (a path; PATH is not searched) with arguments argv[1..] passed verbatim, inherits stdin, stdout
/// and stderr, and waits for it. Returns its exit status (0..255), or 128 + the signal number if a signal ended
/// it (the shell's convention). Throws std::invalid_argument for an empty argv and std::runtime_error naming the
/// program if it cannot be started (missing, not executable, out of resources).
int runProcess(const std::vector<std::string>& argv);

}  // namespace rclrc_cli
