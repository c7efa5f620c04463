#include "run/run_history.hpp"

#include <cstdio>
#include <ctime>

namespace dustdem {

namespace {

// spdlog's "[YYYY-MM-DD HH:MM:SS.mmm] [level] message": the timestamp, its seconds from the
// epoch (the zone is the same for every line, so differences are right), and the message.
struct Line {
  bool ok = false;
  std::string stamp, level, message;
  double seconds = 0;
};

Line parse_line(const std::string& text) {
  Line l;
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0;
  char level[16] = {};
  int used = 0;
  if (std::sscanf(text.c_str(), "[%d-%d-%d %d:%d:%lf] [%15[a-z]] %n", &year, &month, &day, &hour, &minute, &second, level, &used) != 7 ||
      used == 0)
    return l;
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  l.seconds = static_cast<double>(::timegm(&tm)) + second;
  l.stamp = text.substr(1, text.find(']') - 1);
  l.level = level;
  l.message = text.substr(static_cast<std::size_t>(used));
  l.ok = true;
  return l;
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// The integer after `key` in `s` (e.g. "step " in "... at step 42 (phi ..."), if there is one.
bool integer_after(const std::string& s, const std::string& key, std::int64_t& value) {
  const std::size_t at = s.find(key);
  if (at == std::string::npos) return false;
  long long v = 0;
  if (std::sscanf(s.c_str() + at + key.size(), "%lld", &v) != 1) return false;
  value = v;
  return true;
}

// Lines a resume writes before its "resuming" line (the checkpoint it had to set aside, a
// temporary it removed): not the previous stint's, whose process is gone.
bool before_a_start(const std::string& m) {
  return starts_with(m, "skipping unusable checkpoint") || m.find("a temporary checkpoint left by a writer that is gone") != std::string::npos;
}

// "machine: host H; CPU M; R rank(s) x T thread(s); dustdem V" into s.machine, workers, version.
void read_machine_line(const std::string& m, Stint& s) {
  const std::string rest = m.substr(9);
  const std::size_t workers = rest.find(" rank(s) x ");
  const std::size_t cut = workers == std::string::npos ? std::string::npos : rest.rfind("; ", workers);
  s.machine = rest.substr(0, cut);
  if (cut == std::string::npos) return;
  const std::size_t end = rest.find("; ", workers);
  s.workers = rest.substr(cut + 2, end == std::string::npos ? std::string::npos : end - cut - 2);
  if (end != std::string::npos && rest.compare(end, 10, "; dustdem ") == 0) s.version = rest.substr(end + 10);
}

}  // namespace

RunHistory run_history(const std::vector<std::string>& log_lines) {
  RunHistory h;
  double began = 0;     // the current stint's first line [s from the epoch]
  bool closed = true;   // the current stint has written its closing line (or there is none)
  for (const std::string& text : log_lines) {
    const Line l = parse_line(text);
    if (!l.ok) continue;  // a line cut off by a kill, or not spdlog's
    const std::string& m = l.message;
    // A stint starts at "dustdem V: compressing ..." or "resuming DIR from CKPT (step N, ...";
    // a start again announces itself first ("resume DIR: no checkpoint yet ... starts again").
    const std::size_t compressing = m.find(": compressing ");
    const bool again = l.level == "warn" && starts_with(m, "resume ") && m.find("starts again from step 0") != std::string::npos;
    const bool compress = l.level == "info" && starts_with(m, "dustdem ") && compressing != std::string::npos;
    const bool resume = l.level == "info" && starts_with(m, "resuming ") && m.find(" from ") != std::string::npos;
    // The compress line of a start again belongs to the stint its note began.
    const bool announced = compress && !h.stints.empty() && h.stints.back().kind == "start again" && h.stints.back().version.empty();
    if (again || resume || (compress && !announced)) {
      Stint s;
      s.kind = again ? "start again" : resume ? "resume" : "compress";
      if (resume) integer_after(m, " (step ", s.first_step);
      s.last_step = resume ? s.first_step : -1;
      s.began = l.stamp;
      began = l.seconds;
      closed = false;
      h.stints.push_back(s);
    }
    if (h.stints.empty() || before_a_start(m)) continue;
    Stint& s = h.stints.back();
    if (closed) {  // after the closing line: only a start that failed writes here
      if (l.level == "error" || l.level == "critical") ++h.failed_starts;
      continue;
    }
    s.ended = l.stamp;
    s.seconds = l.seconds - began;
    std::int64_t step = 0;
    if (compress) {
      s.version = m.substr(8, compressing - 8);
    } else if (starts_with(m, "machine: ")) {
      read_machine_line(m, s);
    } else if (starts_with(m, "step ") && integer_after(m, "step ", step)) {
      s.last_step = step;
    } else if (m.find(" steps in ") != std::string::npos && m.find(" particle-steps/s on ") != std::string::npos) {
      std::int64_t ran = 0;
      if (integer_after(m, "", ran)) s.last_step = s.first_step + ran;
      if (s.workers.empty()) s.workers = m.substr(m.find(" particle-steps/s on ") + 21);
    } else if (starts_with(m, "reached phi_stop")) {
      s.ending = "reached phi_stop";
      if (integer_after(m, " at step ", step)) s.last_step = step;
      closed = true;
    } else if (starts_with(m, "stopped at the step limit")) {
      s.ending = "step limit";
      if (integer_after(m, "step limit ", step)) s.last_step = step;
      closed = true;
    } else if (starts_with(m, "stopped by signal")) {
      std::int64_t signal = 0;
      integer_after(m, "signal ", signal);
      s.ending = "signal " + std::to_string(signal);
      if (integer_after(m, " at step ", step)) s.last_step = step;
      closed = true;
    } else if (l.level == "error" || l.level == "critical") {
      s.ending = "failed: " + m;
      closed = true;
    } else if (starts_with(m, "snapshot ") && integer_after(m, ", step ", step)) {
      s.last_step = step;
    }
  }
  for (Stint& s : h.stints) {
    if (s.ending.empty()) s.ending = "cut off";  // killed, or the machine went: no closing line
    h.seconds += s.seconds;
  }
  return h;
}

}  // namespace dustdem
