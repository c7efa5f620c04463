#pragma once
// The stints of a run as its run.log tells them: every start (compress, resume, or a start
// again), its machine line, how far it got and how it ended — the record a run chained over
// several sessions and machines needs (steps, wall time, resumes, threads, machine). A pure
// function of the log's lines, so it is tested on written logs (tests/test_run_history.cpp).
#include <cstdint>
#include <string>
#include <vector>

namespace dustdem {

struct Stint {
  std::string kind;                 // "compress", "resume" or "start again" (a resume before any checkpoint)
  std::string began, ended;         // the timestamps of its first and last line ("YYYY-MM-DD HH:MM:SS.mmm")
  double seconds = 0;               // ended − began (a stint cut off: up to its last line)
  std::int64_t first_step = 0;      // the step it started from
  std::int64_t last_step = -1;      // the last step its lines name (−1: none)
  std::string ending;               // "reached phi_stop", "step limit", "signal N", "failed: …", "cut off" (no closing
                                    // line: killed, or the machine went), "running" or "starting" (see run_history)
  std::string workers;              // "R rank(s) x T thread(s)" (or "T thread(s)" from older logs); "" if not logged
  std::string machine;              // "host H; CPU M" from its machine line; "" if not logged (before 0.5.2)
  std::string version;              // the dustdem version that ran it; "" if not logged
};

struct RunHistory {
  std::vector<Stint> stints;
  double seconds = 0;     // the stints' wall time, summed
  int failed_starts = 0;  // resumes that failed or died before they began (before their "resuming" line)
  int resumes() const { return stints.empty() ? 0 : static_cast<int>(stints.size()) - 1; }
};

// `held_since`: when a live process took the run's lock (seconds from the epoch, UTC), or 0 if
// none holds it. A stint begun since then is that process's: "running" (or "starting" while a
// resume has not said "resuming" yet); without a holder such an unfinished opening is a start
// that died before it began, counted in failed_starts, not a stint.
RunHistory run_history(const std::vector<std::string>& log_lines, double held_since = 0);

// A line a process writes as it starts on the run (a resume's opening line, "resuming", a start
// again's note, "compressing"): what run.log says before it is a process that is gone.
bool written_at_a_start(const std::string& log_line);

}  // namespace dustdem
