#include "run/run_status.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "io/checkpoint_file.hpp"
#include "io/run_directory.hpp"
#include "model/material.hpp"
#include "run/run_config.hpp"
#include "util/shell_quote.hpp"

namespace dustdem {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A progress line of the run loop: "... step N phi X P ... | R steps/s ...".
struct Progress {
  std::int64_t step = 0;
  double phi = 0, steps_per_s = 0;
};

bool parse_progress(const std::string& line, Progress& p) {
  const std::size_t at = line.find("] step ");
  const std::size_t bar = line.find(" | ", at == std::string::npos ? 0 : at);
  if (at == std::string::npos || bar == std::string::npos) return false;
  long long step = 0;
  if (std::sscanf(line.c_str() + at, "] step %lld phi %lf", &step, &p.phi) != 2) return false;
  if (std::sscanf(line.c_str() + bar, " | %lf steps/s", &p.steps_per_s) != 1) return false;
  p.step = step;
  return true;
}

// The newest progress line written since the last start (compress or resume) in run.log:
// one from before a restart describes a process that is gone.
bool newest_progress(const std::vector<std::string>& log, Progress& out) {
  for (auto it = log.rbegin(); it != log.rend(); ++it) {
    if (written_at_a_start(*it)) return false;  // older lines are a process that is gone
    if (parse_progress(*it, out)) return true;
  }
  return false;
}

// The lock file's "YYYY-MM-DDTHH:MM:SSZ" as seconds from the epoch; 1 (long ago: every stint
// is then after it) if it does not read as one.
double utc_seconds(const std::string& iso) {
  std::tm tm{};
  if (std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%dZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec) != 6) return 1;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(::timegm(&tm));
}

}  // namespace

const char* to_string(RunStatus::State s) {
  switch (s) {
    case RunStatus::State::Running: return "running";
    case RunStatus::State::Finished: return "finished";
    case RunStatus::State::Stopped: break;
  }
  return "stopped";
}

RunStatus read_run_status(const std::string& run_dir) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(fmt::format("{}: no such run directory", run_dir));
  RunStatus st;
  st.run_dir = run_dir;
  st.lock = query_run_lock(run_dir);

  // The configuration and φ: the newest checkpoint that reads (read only: a corrupt one is
  // left for resume to set aside), else config.json of a run that has none yet.
  std::string config_json, config_from;
  for (const auto& path : RunDirectory(run_dir).checkpoints_newest_first()) {
    try {
      const CheckpointData d = read_checkpoint(path);
      config_json = d.config_json;
      config_from = path;
      st.checkpoint = path;
      st.checkpoint_step = d.engine.step;
      st.step = d.engine.step;
      const double r1 = Material::from(RunConfig::from_json(d.config_json, path).material).r1, L = d.engine.L;
      st.phi = 4.0 * std::numbers::pi * r1 * r1 * r1 * static_cast<double>(d.engine.particles.size()) / (3.0 * L * L * L);
      st.phi_from = "checkpoint";
      const auto age = fs::file_time_type::clock::now() - fs::last_write_time(path);
      st.checkpoint_age_s = std::chrono::duration<double>(age).count();
      break;
    } catch (const std::exception&) {
      // removed by the run between the listing and the read (it keeps two), or corrupt
    }
  }
  if (config_json.empty()) {
    config_from = (dir / "config.json").string();
    config_json = read_text(config_from);
    if (config_json.empty()) throw std::runtime_error(fmt::format("{}: no checkpoint and no config.json (not a dustdem run directory)", run_dir));
  }
  const RunConfig cfg = RunConfig::from_json(config_json, config_from);
  st.phi_stop = cfg.phi_stop;
  st.max_steps = cfg.max_steps;

  const std::vector<std::string> log = lines_of(read_text(dir / "run.log"));
  st.history = run_history(log, st.lock.held ? utc_seconds(st.lock.holder.since) : 0.0);
  st.log_tail.assign(log.end() - static_cast<std::ptrdiff_t>(std::min<std::size_t>(5, log.size())), log.end());
  Progress p;
  if (newest_progress(log, p)) {
    st.steps_per_s = p.steps_per_s;
    if (p.step > st.step) {  // a running run logs progress more often than it checkpoints
      st.step = p.step;
      st.phi = p.phi;
      st.phi_from = "run.log";
    }
  }
  // φ grows as exp(6 C_v t/t_c) (MODEL §6): steps left = ln(φ_stop/φ) t_c/(6 C_v Δt).
  if (st.phi > 0 && st.steps_per_s > 0 && st.phi < st.phi_stop)
    st.seconds_left = std::log(st.phi_stop / st.phi) / (6 * cfg.cv * cfg.dt_tc) / st.steps_per_s;

  if (st.lock.held) {
    st.state = RunStatus::State::Running;
  } else if (!st.checkpoint.empty() && st.phi >= st.phi_stop) {
    st.state = RunStatus::State::Finished;
  } else {
    st.state = RunStatus::State::Stopped;
    st.step_limit = st.max_steps > 0 && st.step >= st.max_steps;
    if (!st.checkpoint.empty())
      st.resume_command = "dustdem resume " + shell_quote(run_dir) + (st.step_limit ? " --max-steps 0" : "");
  }
  return st;
}

}  // namespace dustdem
