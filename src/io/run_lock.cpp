#include "io/run_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "util/machine.hpp"

namespace dustdem {

namespace {

namespace fs = std::filesystem;

std::string read_all(int fd) {
  std::string text;
  char buf[512];
  for (off_t at = 0;;) {
    const ssize_t got = ::pread(fd, buf, sizeof buf, at);
    if (got <= 0) break;
    text.append(buf, static_cast<std::size_t>(got));
    at += got;
    if (text.size() > 4096) break;  // ours are ~100 bytes; anything longer is not ours
  }
  return text;
}

LockHolder parse_holder(const std::string& text) {
  LockHolder h;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "pid") {
      try {
        h.pid = std::stol(value);
      } catch (const std::exception&) {
        h.pid = 0;
      }
    } else if (key == "host") {
      h.host = value;
    } else if (key == "since") {
      h.since = value;
    }
  }
  return h;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The holder writes its name just after taking the lock: a reader that comes in between
// sees an empty file, so it looks again for a moment before it gives up.
LockHolder holder_of(int fd) {
  LockHolder h = parse_holder(read_all(fd));
  for (int k = 0; k < 20 && h.pid == 0; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    h = parse_holder(read_all(fd));
  }
  return h;
}

std::string describe(const LockHolder& h) {
  return fmt::format("dustdem pid {} on host {} (since {})", h.pid, h.host.empty() ? "?" : h.host, h.since.empty() ? "?" : h.since);
}

std::string in_use_message(const std::string& run_dir, const std::string& path, const LockHolder& h) {
  if (h.pid == 0) return fmt::format("{} is in use by another dustdem process (its lock file {} names none yet)", run_dir, path);
  return fmt::format("{} is in use by {}; wait for it or stop it with kill -TERM {}", run_dir, describe(h), h.pid);
}

}  // namespace

void refuse_if_in_use(const std::string& run_dir) {
  const LockQuery q = query_run_lock(run_dir);
  if (q.held) throw RunDirInUse(in_use_message(run_dir, run_lock_path(run_dir), q.holder));
}

std::string run_lock_path(const std::string& run_dir) { return (fs::path(run_dir) / ".lock").string(); }

RunLock RunLock::for_run(const std::string& run_dir) { return RunLock(run_lock_path(run_dir), run_dir, false); }

RunLock RunLock::for_analysis(const std::string& run_dir) {
  return RunLock((fs::path(run_dir) / "analysis.lock").string(), run_dir, true);
}

RunLock::RunLock(const std::string& path, const std::string& run_dir, bool wait) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(fmt::format("{}: cannot open the lock file: {}", path, std::strerror(errno)));
  // A dustdem status looks at the lock with a shared flock for a moment; a few tries keep such
  // a look from being taken for a running process.
  bool locked = false;
  for (int k = 0; k < 10 && !locked; ++k) {
    if (k) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    locked = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
    if (!locked && errno != EWOULDBLOCK && errno != EINTR) {
      const int err = errno;
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(fmt::format("{}: cannot lock: {}", path, std::strerror(err)));
    }
  }
  if (!locked && !wait) {
    const LockHolder h = holder_of(fd_);
    ::close(fd_);
    fd_ = -1;
    throw RunDirInUse(in_use_message(run_dir, path, h));
  }
  if (!locked) {
    spdlog::info("waiting for {} to finish its work on {}", describe(holder_of(fd_)), run_dir);
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(fmt::format("{}: cannot lock: {}", path, std::strerror(err)));
    }
  }
  const LockHolder old = parse_holder(read_all(fd_));
  if (old.pid != 0 && old.pid != static_cast<long>(::getpid()))
    spdlog::warn("{}: taking over a stale lock of {}: that process is gone", path, describe(old));
  const std::string text = fmt::format("pid={}\nhost={}\nsince={}\n", ::getpid(), host_name(), utc_now());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(fmt::format("{}: cannot write the lock file: {}", path, std::strerror(err)));
  }
}

RunLock::~RunLock() {
  if (fd_ < 0) return;
  // Emptied first so that the file names nobody once the lock is free; should that fail, the
  // next holder only warns about a stale lock.
  if (::ftruncate(fd_, 0) != 0) spdlog::debug("could not empty a lock file: {}", std::strerror(errno));
  ::close(fd_);
}

LockQuery query_run_lock(const std::string& run_dir) {
  LockQuery q;
  const int fd = ::open(run_lock_path(run_dir).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return q;  // never locked
  if (::flock(fd, LOCK_SH | LOCK_NB) == 0) {
    ::flock(fd, LOCK_UN);
    q.holder = parse_holder(read_all(fd));
  } else {
    q.held = true;
    q.holder = holder_of(fd);
  }
  ::close(fd);
  return q;
}

}  // namespace dustdem
