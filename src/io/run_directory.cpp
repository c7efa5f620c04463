#include "io/run_directory.hpp"

#include <signal.h>
#include <sys/types.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "io/atomic_write.hpp"
#include "io/posix_file.hpp"

namespace dustdem {

namespace fs = std::filesystem;

std::string RunDirectory::in(const std::string& name) const { return (fs::path(path_) / name).string(); }

std::string RunDirectory::checkpoint_path(std::int64_t step) const {
  return (fs::path(path_) / "checkpoints" / fmt::format("ckpt_{}.h5", step)).string();
}

std::string RunDirectory::snapshot_path(double phi_mark) const {
  return (fs::path(path_) / "snapshots" / fmt::format("phi_{:.3f}.h5", phi_mark)).string();
}

bool RunDirectory::holds_results() const {
  const fs::path dir(path_);
  return fs::exists(dir / "timeseries.csv") || fs::exists(dir / "checkpoints") || fs::exists(dir / "snapshots");
}

void RunDirectory::clear_results(bool keep_log) const {
  for (const char* old : {"timeseries.csv", "kinetic_pressure.csv", "checkpoints", "snapshots", "config.json", "run.log", "run.xdmf", "analysis",
                          "analysis.partial", "analysis.old"})
    if (!(keep_log && std::string_view(old) == "run.log")) fs::remove_all(fs::path(path_) / old);
}

void RunDirectory::create_root() const { fs::create_directories(path_); }

void RunDirectory::create_layout() const {
  fs::create_directories(fs::path(path_) / "checkpoints");
  fs::create_directories(fs::path(path_) / "snapshots");
}

void RunDirectory::write_config(const std::string& json) const {
  write_atomically(config_path(), true, [&](const std::string& tmp) { write_text_file(tmp, json); });
}

std::optional<std::string> RunDirectory::read_config() const {
  if (!fs::exists(config_path())) return std::nullopt;
  std::ifstream in(config_path(), std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot be opened", config_path()));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(fmt::format("{}: cannot be read", config_path()));
  return text;
}

std::string RunDirectory::signs_of_progress() const {
  const fs::path dir(path_);
  for (const char* sub : {"checkpoints", "snapshots"})
    if (fs::is_directory(dir / sub))
      for (const auto& e : fs::directory_iterator(dir / sub)) return fmt::format("{} is there", e.path().string());
  for (const char* name : {"analysis", "analysis.partial", "analysis.old", "run.xdmf"})
    if (fs::exists(dir / name)) return fmt::format("{} is there", (dir / name).string());
  // Lines a run writes only after it has checkpointed (a stop, the end, a resume).
  std::ifstream log(log_path());
  for (std::string line; std::getline(log, line);)
    for (const char* mark : {"stopped by signal", "stopped at the step limit", "reached phi_stop", "resuming "})
      if (line.find(mark) != std::string::npos) return fmt::format("{} says \"{}\"", log_path(), mark);
  return {};
}

std::vector<std::string> RunDirectory::checkpoints_newest_first() const {
  std::vector<std::pair<std::int64_t, std::string>> found;
  const fs::path dir = fs::path(path_) / "checkpoints";
  if (!fs::is_directory(dir)) return {};
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("ckpt_", 0) != 0 || e.path().extension() != ".h5") continue;  // skips temporaries
    try {
      found.emplace_back(std::stoll(name.substr(5, name.size() - 8)), e.path().string());
    } catch (const std::exception&) {
    }
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

void RunDirectory::keep_newest_checkpoints(std::size_t count) const {
  const auto all = checkpoints_newest_first();
  for (std::size_t k = count; k < all.size(); ++k) fs::remove(all[k]);
}

std::vector<std::string> RunDirectory::remove_stale_temporaries() const {
  std::vector<std::string> removed;
  const fs::path dir = fs::path(path_) / "checkpoints";
  if (!fs::is_directory(dir)) return removed;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::size_t tmp = name.rfind(".tmp.");
    if (name.rfind(".ckpt_", 0) != 0 || tmp == std::string::npos) continue;  // atomic_write's naming
    const std::string pid_text = name.substr(tmp + 5);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos || pid_text.size() > 9) continue;
    const auto pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid <= 0 || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge (EPERM)
    std::error_code ec;
    if (fs::remove(e.path(), ec)) removed.push_back(e.path().string());
  }
  return removed;
}

std::string RunDirectory::set_aside(const std::string& checkpoint) const {
  const std::string aside = checkpoint + ".corrupt";
  std::error_code ec;
  fs::rename(checkpoint, aside, ec);
  return aside;
}

}  // namespace dustdem
