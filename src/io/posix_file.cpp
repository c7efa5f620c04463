#include "io/posix_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace dustdem {

void refuse_if_unavailable(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FileUnavailable(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  // The same lock HDF5 takes (flock, not fcntl): only a writer's exclusive lock blocks it.
  const int rc = ::flock(fd, LOCK_SH | LOCK_NB);
  const int err = errno;
  if (rc == 0) ::flock(fd, LOCK_UN);
  ::close(fd);
  if (rc != 0 && (err == EWOULDBLOCK || err == EAGAIN))
    throw FileUnavailable(fmt::format("{}: in use by another program (it holds the file locked for writing); close it and retry",
                                      path));
}

void write_file_bytes(const std::string& path, const std::vector<char>& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("{}: cannot create: {}", path, std::strerror(errno)));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw std::runtime_error(fmt::format("{}: write failed: {}", path, std::strerror(err)));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw std::runtime_error(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
}

void write_text_file(const std::string& path, const std::string& text) { write_file_bytes(path, {text.begin(), text.end()}); }

}  // namespace dustdem
