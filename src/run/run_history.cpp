#include "run/run_history.hpp"

#include <algorithm>
#include <charconv>
#include <ctime>

namespace dustdem {

namespace {

// The run log's line "[YYYY-MM-DD HH:MM:SS.mmm] [level] message" (io/run_log.cpp; UTC since
// 0.5.2, local time before — the same zone throughout a log on one machine): the stamp, its
// seconds from the epoch, the level and the message. Anything else (a line cut off by a kill,
// another program's) is not a line of the log.
struct Line {
  bool ok = false;
  std::string stamp, level, message;
  double seconds = 0;
};

bool digits(const std::string& s, std::size_t from, std::size_t n, int& value) {
  if (s.size() < from + n) return false;
  const auto r = std::from_chars(s.data() + from, s.data() + from + n, value);
  return r.ec == std::errc() && r.ptr == s.data() + from + n;
}

Line parse_line(const std::string& text) {
  Line l;
  // Fixed width: [0] '[', date 1-10, ' ', time 12-23, ']' at 24, then " [level] ".
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0, milli = 0;
  if (text.size() < 28 || text[0] != '[' || text[5] != '-' || text[8] != '-' || text[11] != ' ' || text[14] != ':' || text[17] != ':' ||
      text[20] != '.' || text[24] != ']' || text[25] != ' ' || text[26] != '[')
    return l;
  if (!digits(text, 1, 4, year) || !digits(text, 6, 2, month) || !digits(text, 9, 2, day) || !digits(text, 12, 2, hour) ||
      !digits(text, 15, 2, minute) || !digits(text, 18, 2, second) || !digits(text, 21, 3, milli))
    return l;
  const std::size_t close = text.find("] ", 27);
  if (close == std::string::npos || close - 27 > 16) return l;
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = second;
  l.seconds = static_cast<double>(::timegm(&tm)) + 1e-3 * milli;
  l.stamp = text.substr(1, 23);
  l.level = text.substr(27, close - 27);
  l.message = text.substr(close + 2);
  l.ok = true;
  return l;
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// The integer after the last `key` in `s` (e.g. "(step " in "resuming DIR from CKPT (step 42, ...":
// the last, since a path may hold the key too), if there is one.
bool integer_after(const std::string& s, const std::string& key, std::int64_t& value) {
  const std::size_t at = s.rfind(key);
  if (at == std::string::npos) return false;
  const char* from = s.data() + at + key.size();
  return std::from_chars(from, s.data() + s.size(), value).ec == std::errc();
}

// Lines a resume writes before its "resuming" line (a checkpoint set aside, a temporary removed);
// logs before 0.5.2 have no opening line, and these are not the previous process's.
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

bool is_error(const Line& l) { return l.level == "error" || l.level == "critical"; }
bool is_warning(const Line& l) { return l.level == "warning" || l.level == "warn"; }

// The lines a process writes as it starts on a run. A stint starts at: "resume DIR: opening the
// newest valid checkpoint" (0.5.2), then "resuming DIR from CKPT (step N, ..."; a start again's
// note "resume DIR: no checkpoint yet ... starts again from step 0", then "dustdem V:
// compressing ..."; or that compress line alone.
struct StartMarks {
  std::size_t compressing = std::string::npos;  // where ": compressing " is in the message
  bool opening = false, again = false, compress = false, resuming = false;
  bool any() const { return opening || again || compress || resuming; }
};

StartMarks start_marks(const Line& l) {
  const std::string& m = l.message;
  StartMarks k;
  k.compressing = m.find(": compressing ");
  k.opening = l.level == "info" && starts_with(m, "resume ") && m.find(": opening the newest valid checkpoint") != std::string::npos;
  k.again = is_warning(l) && starts_with(m, "resume ") && m.find("starts again from step 0") != std::string::npos;
  k.compress = l.level == "info" && starts_with(m, "dustdem ") && k.compressing != std::string::npos;
  k.resuming = l.level == "info" && starts_with(m, "resuming ") && m.find(" from ") != std::string::npos;
  return k;
}

}  // namespace

bool written_at_a_start(const std::string& log_line) {
  const Line l = parse_line(log_line);
  return l.ok && start_marks(l).any();
}

RunHistory run_history(const std::vector<std::string>& log_lines, double held_since) {
  RunHistory h;
  double began = 0;        // the current stint's first line [s from the epoch]
  bool closed = true;      // the current stint has written its closing line (or there is none)
  bool opening = false;    // the current stint is a resume that has not said "resuming" yet
  bool set_aside = false;  // a pre-0.5.2 resume's first lines (no opening line) were seen: an error next is its
  const auto drop_opening = [&] {  // a resume that died or failed before "resuming": not a stint
    h.stints.pop_back();
    ++h.failed_starts;
    opening = false;
    closed = true;
  };
  const auto open = [&](const Line& l, const char* kind) {
    if (opening) drop_opening();
    if (!h.stints.empty() && !closed) h.stints.back().ending = "cut off";  // its process is gone
    Stint s;
    s.kind = kind;
    s.began = s.ended = l.stamp;
    began = l.seconds;
    closed = false;
    h.stints.push_back(s);
  };
  for (const std::string& text : log_lines) {
    const Line l = parse_line(text);
    if (!l.ok) continue;
    const std::string& m = l.message;
    const StartMarks start = start_marks(l);
    const std::size_t compressing = start.compressing;
    const bool opening_line = start.opening, again = start.again, compress = start.compress, resuming = start.resuming;
    const bool announced = !h.stints.empty() && !closed && ((compress && h.stints.back().kind == "start again" && h.stints.back().version.empty()) ||
                                                            (resuming && opening));
    if (opening_line) {
      open(l, "resume");
      opening = true;
    } else if (again || ((compress || resuming) && !announced)) {
      open(l, again ? "start again" : compress ? "compress" : "resume");
      opening = false;
    } else if (h.stints.empty()) {
      continue;
    } else if (before_a_start(m) && !opening) {
      set_aside = true;
      continue;
    }
    const bool after_set_aside = set_aside;
    set_aside = false;
    Stint& s = h.stints.back();
    if (closed || (after_set_aside && is_error(l))) {  // only a start that failed before it opened writes here
      if (is_error(l)) ++h.failed_starts;
      continue;
    }
    s.ended = l.stamp;
    s.seconds = std::max(0.0, l.seconds - began);  // a clock stepped back: no negative time
    std::int64_t step = 0;
    if (compress) {
      s.version = m.substr(8, compressing - 8);
      s.first_step = 0;
    } else if (resuming) {
      opening = false;
      integer_after(m, " (step ", s.first_step);
      s.last_step = s.first_step;
    } else if (starts_with(m, "machine: ")) {
      read_machine_line(m, s);
    } else if (starts_with(m, "step ") && integer_after(m, "step ", step)) {
      s.last_step = std::max(s.last_step, step);
    } else if (m.find(" steps in ") != std::string::npos && m.find(" particle-steps/s on ") != std::string::npos) {
      std::int64_t ran = 0;
      if (std::from_chars(m.data(), m.data() + m.size(), ran).ec == std::errc()) s.last_step = std::max(s.last_step, s.first_step + ran);
      if (s.workers.empty()) s.workers = m.substr(m.find(" particle-steps/s on ") + 21);
    } else if (starts_with(m, "reached phi_stop")) {
      s.ending = "reached phi_stop";
      if (integer_after(m, " at step ", step)) s.last_step = std::max(s.last_step, step);
      closed = true;
    } else if (starts_with(m, "stopped at the step limit")) {
      s.ending = "step limit";  // a limit below the step it resumed at stops it where it was
      if (integer_after(m, "step limit ", step)) s.last_step = std::max(s.last_step, step);
      closed = true;
    } else if (starts_with(m, "stopped by signal")) {
      std::int64_t signal = 0;
      integer_after(m, "signal ", signal);
      s.ending = "signal " + std::to_string(signal);
      if (integer_after(m, " at step ", step)) s.last_step = std::max(s.last_step, step);
      closed = true;
    } else if (is_error(l)) {
      if (opening) {  // a resume that failed before it began: not a stint
        drop_opening();
        continue;
      }
      s.ending = "failed: " + m;
      closed = true;
    } else if (starts_with(m, "snapshot ") && integer_after(m, ", step ", step)) {
      s.last_step = std::max(s.last_step, step);
    }
  }
  // The last stint: the lock holder's if begun since it took the lock (2 s for the clocks of
  // the stamp and the lock file), else its process is gone.
  const bool holders = !h.stints.empty() && !closed && held_since > 0 && began >= held_since - 2;
  if (opening && !holders) drop_opening();
  else if (holders) h.stints.back().ending = opening ? "starting" : "running";
  for (Stint& s : h.stints) {
    if (s.ending.empty()) s.ending = "cut off";  // killed, or the machine went: no closing line
    h.seconds += s.seconds;
  }
  return h;
}

}  // namespace dustdem
