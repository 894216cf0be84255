#include "run_process.hpp"

#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cerrno>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace rclrc_cli {
namespace {

std::vector<char*> argvPointers(const std::vector<std::string>& argv) {
  if (argv.empty() || argv[0].empty()) throw std::invalid_argument("runProcess: empty command");
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));  // execv's signature only
  args.push_back(nullptr);
  return args;
}

int waitFor(pid_t pid, const std::string& name) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(name + ": waitpid: " + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

int runProcess(const std::vector<std::string>& argv) {
  std::vector<char*> args = argvPointers(argv);
  pid_t pid = 0;
  // glibc's posix_spawn reports a failed exec as its return value (not as exit status 127 of the child).
  const int err = posix_spawn(&pid, argv[0].c_str(), nullptr, nullptr, args.data(), environ);
  if (err != 0) throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(err));
  return waitFor(pid, argv[0]);
}

GatedProcess::GatedProcess(const std::vector<std::string>& argv) : name_(argv.empty() ? "" : argv[0]) {
  std::vector<char*> args = argvPointers(argv);
  int sv[2];
  // Close-on-exec on both ends: the child gets its end only as the stdin that dup2 makes (not close-on-exec).
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw std::runtime_error(name_ + ": socketpair: " + std::strerror(errno));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, sv[1], STDIN_FILENO);
  const int err = posix_spawn(&pid_, argv[0].c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(sv[1]);
  if (err != 0) {
    close(sv[0]);
    pid_ = -1;
    throw std::runtime_error(name_ + ": cannot start: " + std::strerror(err));
  }
  fd_ = sv[0];
}

GatedProcess::~GatedProcess() { cancel(); }

int GatedProcess::release() {
  if (pid_ < 0) throw std::logic_error(name_ + ": GatedProcess released twice or after cancel");
  static const char kGo[] = "go\n";
  // MSG_NOSIGNAL: a child that has exited (e.g. its import failed) gives EPIPE here, and its exit status below.
  ssize_t sent = 0;
  do sent = send(fd_, kGo, sizeof kGo - 1, MSG_NOSIGNAL);
  while (sent < 0 && errno == EINTR);
  close(fd_);
  fd_ = -1;
  return wait();
}

void GatedProcess::cancel() noexcept {
  // The signal first, while the gate is still shut: a child that read the end of input could act on it before.
  if (pid_ >= 0) kill(pid_, SIGTERM);  // at once: a child still importing would read the end of input only later
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  if (pid_ >= 0) {
    try {
      wait();
    } catch (...) {  // waitpid failed: nothing left to do for a child that cannot be waited for
    }
  }
}

int GatedProcess::wait() {
  const pid_t pid = pid_;
  pid_ = -1;
  return waitFor(pid, name_);
}

}  // namespace rclrc_cli
