// dustdem status RUN_DIR [--json]: is the run going, how far is it, when will it be done, how
// to continue it, and its history: every stint with its steps, wall time, threads and machine
// (run/run_status.hpp, run/run_history.hpp). Reads only; safe on a running run.
#include <cmath>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "app/commands.hpp"
#include "run/run_status.hpp"
#include "util/json_writer.hpp"

namespace dustdem::app {

namespace {

std::string duration(double s) {
  if (s < 120) return fmt::format("{:.0f} s", s);
  if (s < 7200) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

// Text from run.log or the lock file as the terminal shows it: control characters (an escape
// sequence written into a log) as '?'.
std::string printable(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return s;
}

std::string step_range(const Stint& s) {
  return s.last_step >= 0 ? fmt::format("steps {} -> {}", s.first_step, s.last_step) : fmt::format("from step {}", s.first_step);
}

void print_history(const RunHistory& h) {
  if (h.stints.empty()) return;
  fmt::print("  history: {} stint(s), {} resume(s), {} of wall time{}\n", h.stints.size(), h.resumes(), duration(h.seconds),
             h.failed_starts ? fmt::format(", {} failed start(s)", h.failed_starts) : std::string());
  for (std::size_t k = 0; k < h.stints.size(); ++k) {
    const Stint& s = h.stints[k];
    fmt::print("    {}. {} {} -> {} ({}), {}, {}; {}; {}{}\n", k + 1, s.kind, s.began.substr(0, 19), s.ended.substr(0, 19), duration(s.seconds),
               step_range(s), printable(s.ending), s.workers.empty() ? "threads not logged" : printable(s.workers),
               s.machine.empty() ? "machine not logged" : printable(s.machine), s.version.empty() ? "" : "; dustdem " + printable(s.version));
  }
}

void print_text(const RunStatus& st) {
  const LockHolder& h = st.lock.holder;
  if (st.state == RunStatus::State::Running)
    fmt::print("{}: running (dustdem pid {} on host {}, since {})\n", st.run_dir, h.pid, h.host, h.since);
  else if (h.pid != 0)
    fmt::print("{}: {} (its last process, pid {} on host {}, ended without releasing the lock: killed or crashed)\n", st.run_dir,
               to_string(st.state), h.pid, h.host);
  else
    fmt::print("{}: {}{}\n", st.run_dir, to_string(st.state), st.step_limit ? " at its step limit" : "");
  if (st.phi > 0)
    fmt::print("  phi {:.5f} of phi_stop {:g} at step {} (from the {})\n", st.phi, st.phi_stop, st.step,
               st.phi_from == "run.log" ? "newest progress line of run.log" : "newest checkpoint");
  else
    fmt::print("  phi_stop {:g}; no checkpoint or progress line yet\n", st.phi_stop);
  if (st.steps_per_s > 0)
    fmt::print("  speed {:.4g} steps/s (newest progress line of run.log){}\n", st.steps_per_s,
               st.seconds_left > 0 ? fmt::format(", {} left at that speed", duration(st.seconds_left)) : "");
  else
    fmt::print("  speed not known yet (no progress line in run.log since the last start)\n");
  if (!st.checkpoint.empty())
    fmt::print("  newest checkpoint {} (step {}, written {} ago)\n", st.checkpoint, st.checkpoint_step, duration(st.checkpoint_age_s));
  else
    fmt::print("  no valid checkpoint yet\n");
  if (!st.log_tail.empty()) fmt::print("  run.log ends:\n");
  for (const auto& line : st.log_tail) fmt::print("    {}\n", printable(line));
  print_history(st.history);
  if (!st.resume_command.empty()) fmt::print("  continue with: {}\n", st.resume_command);
}

// Numbers that are not known are null.
std::string known(double x) { return x > 0 ? json_number(x) : "null"; }

std::string history_json(const RunHistory& h) {
  std::string stints;
  for (std::size_t k = 0; k < h.stints.size(); ++k) {
    const Stint& s = h.stints[k];
    stints += fmt::format("{}{{\"kind\": {}, \"began\": {}, \"ended\": {}, \"seconds\": {}, \"first_step\": {}, \"last_step\": {}, "
                          "\"ending\": {}, \"workers\": {}, \"machine\": {}, \"version\": {}}}",
                          k ? ", " : "", json_text(s.kind), json_text(s.began), json_text(s.ended), json_number(s.seconds), s.first_step,
                          s.last_step >= 0 ? std::to_string(s.last_step) : "null", json_text(s.ending),
                          s.workers.empty() ? "null" : json_text(s.workers), s.machine.empty() ? "null" : json_text(s.machine),
                          s.version.empty() ? "null" : json_text(s.version));
  }
  return fmt::format("\"history\": {{\"stints\": [{}], \"resumes\": {}, \"wall_seconds\": {}, \"failed_starts\": {}}}", stints,
                     h.resumes(), json_number(h.seconds), h.failed_starts);
}

void print_json(const RunStatus& st) {
  const LockHolder& h = st.lock.holder;
  std::string tail;
  for (std::size_t k = 0; k < st.log_tail.size(); ++k) tail += (k ? ", " : "") + json_text(st.log_tail[k]);
  fmt::print(
      "{{\"run_dir\": {}, \"state\": {}, \"running\": {}, \"pid\": {}, \"host\": {}, \"since\": {}, \"phi\": {}, \"phi_stop\": {}, "
      "\"phi_from\": {}, \"step\": {}, \"steps_per_second\": {}, \"seconds_left\": {}, \"step_limit\": {}, \"checkpoint\": {}, "
      "\"checkpoint_step\": {}, \"checkpoint_age_seconds\": {}, \"log_tail\": [{}], \"resume_command\": {}, {}}}\n",
      json_text(st.run_dir), json_text(to_string(st.state)), st.lock.held ? "true" : "false",
      h.pid ? std::to_string(h.pid) : "null", h.pid ? json_text(h.host) : "null", h.pid ? json_text(h.since) : "null", known(st.phi),
      json_number(st.phi_stop), st.phi_from.empty() ? "null" : json_text(st.phi_from), st.step, known(st.steps_per_s),
      known(st.seconds_left), st.step_limit ? "true" : "false", st.checkpoint.empty() ? "null" : json_text(st.checkpoint),
      st.checkpoint.empty() ? "null" : std::to_string(st.checkpoint_step),
      st.checkpoint.empty() ? "null" : json_number(st.checkpoint_age_s), tail,
      st.resume_command.empty() ? "null" : json_text(st.resume_command), history_json(st.history));
}

}  // namespace

void add_status_command(CLI::App& app) {
  auto run_dir = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("status", "is a run going, how far is it, when will it be done, how to continue it");
  cmd->add_option("run_dir", *run_dir, "run directory")->required();
  cmd->add_flag("--json", *json, "one JSON object");
  cmd->callback([run_dir, json] {
    const RunStatus st = read_run_status(*run_dir);
    if (*json) print_json(st);
    else print_text(st);
  });
}

}  // namespace dustdem::app
