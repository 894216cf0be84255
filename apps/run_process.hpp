#pragma once
// Runs a program as a child process without a shell: no quoting, no word splitting, no injection through
// arguments built from user input (e.g. --out).
#include <sys/types.h>

#include <string>
#include <vector>

namespace rclrc_cli {

/// Starts argv[0] (a path; PATH is not searched) with arguments argv[1..] passed verbatim, inherits stdin, stdout
/// and stderr, and waits for it. Returns its exit status (0..255), or 128 + the signal number if a signal ended
/// it (the shell's convention). Throws std::invalid_argument for an empty argv and std::runtime_error naming the
/// program if it cannot be started (missing, not executable, out of resources).
int runProcess(const std::vector<std::string>& argv);

/// A child started early that waits for a go-ahead on its stdin: started as runProcess starts it, but its stdin is
/// one end of a socket pair whose other end this object holds (a socket, so that a child that has already exited
/// makes the go-ahead fail with EPIPE instead of a SIGPIPE in this process). release() sends the line "go" and
/// waits for the child; cancel() and the destructor close the socket without it, end the child (SIGTERM) and wait
/// for it. Used to let the plotting child import matplotlib while the
/// study runs (issue #12). Throws as runProcess does when the child cannot be started.
class GatedProcess {
 public:
  explicit GatedProcess(const std::vector<std::string>& argv);
  ~GatedProcess();
  GatedProcess(const GatedProcess&) = delete;
  GatedProcess& operator=(const GatedProcess&) = delete;
  /// Sends the go-ahead (ignored if the child already exited) and returns the child's exit status, as runProcess.
  int release();
  /// Closes the gate without the go-ahead, ends the child and waits for it; its status is discarded. Idempotent.
  void cancel() noexcept;

 private:
  int wait();
  std::string name_;
  int fd_ = -1;
  pid_t pid_ = -1;
};

}  // namespace rclrc_cli
