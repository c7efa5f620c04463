#include "io/atomic_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

namespace dustdem {

void fsync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error(fmt::format("{}: cannot open for fsync: {}", path, std::strerror(errno)));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw std::runtime_error(fmt::format("{}: fsync failed: {}", path, std::strerror(errno)));
}

void write_atomically(const std::string& path, bool overwrite, const std::function<void(const std::string&)>& write_to) {
  namespace fs = std::filesystem;
  if (!overwrite && fs::exists(path))
    throw std::runtime_error(fmt::format("{}: file exists (use --force to overwrite)", path));
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw std::runtime_error(fmt::format("{}: directory '{}' does not exist", path, dir.string()));
  const std::string tmp = (dir / fmt::format(".{}.tmp.{}", target.filename().string(), ::getpid())).string();
  std::error_code ec;
  fs::remove(tmp, ec);
  try {
    write_to(tmp);
    fsync_path(tmp);
    fs::rename(tmp, target);
    fsync_path(dir.string());
  } catch (const std::runtime_error& e) {
    fs::remove(tmp, ec);
    // Name the file the user knows (ckpt_N.h5), not its temporary name.
    std::string what = e.what();
    for (std::size_t at = what.find(tmp); at != std::string::npos; at = what.find(tmp, at + path.size())) what.replace(at, tmp.size(), path);
    throw std::runtime_error(what);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace dustdem
