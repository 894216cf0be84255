#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "rclrc/model/loaders.hpp"

namespace rclrc {
namespace {

// Closes the descriptor on every path out, exceptions included.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string readTextFile(const std::string& path) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer forever. It does not change reads
  // of a regular file, and nothing else is read.
  const Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) throw LoadError(path + ": cannot open file (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) throw LoadError(path + ": cannot read file (" + std::strerror(errno) + ")");
  if (S_ISDIR(st.st_mode)) throw LoadError(path + ": cannot read file (is a directory)");
  // Devices (/dev/zero), FIFOs and sockets have no end a loader can rely on.
  if (!S_ISREG(st.st_mode)) throw LoadError(path + ": cannot read file (not a regular file)");
  if (st.st_size > kMaxTextFileBytes)
    throw LoadError(path + ": file too large (" + std::to_string(st.st_size) + " bytes, the limit is " +
                    std::to_string(kMaxTextFileBytes) + ")");
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t r = ::read(f.fd, text.data() + got, text.size() - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw LoadError(path + ": cannot read file (" + std::strerror(errno) + ")");
    if (r == 0) break;  // shrank while being read: what is there
    got += static_cast<std::size_t>(r);
  }
  text.resize(got);
  return text;
}

}  // namespace rclrc
