#pragma once
// dustdem status: what a run directory says about its run, read without changing anything
// (the run may be going): whether a process holds the run lock, φ and the step from the
// newest valid checkpoint or, when newer, the newest progress line of run.log, the speed from
// that progress line, the time left at that speed, the tail of run.log, and the run's stints.
#include <cstdint>
#include <string>
#include <vector>

#include "io/run_lock.hpp"
#include "run/run_history.hpp"

namespace dustdem {

struct RunStatus {
  enum class State { Running, Stopped, Finished };
  std::string run_dir;
  State state = State::Stopped;
  LockQuery lock;                 // held: running; not held but naming a pid: that process died holding it
  std::string checkpoint;         // newest valid checkpoint ("" if none)
  std::int64_t checkpoint_step = 0;
  double checkpoint_age_s = 0;    // since it was written
  std::int64_t step = 0;
  double phi = 0, phi_stop = 0;   // phi 0: not known (no checkpoint and no progress line)
  std::string phi_from;           // "checkpoint" or "run.log"
  double steps_per_s = 0;         // 0: not known (no progress line since the last start)
  double seconds_left = 0;        // at that speed; 0: not known
  std::int64_t max_steps = 0;
  bool step_limit = false;        // stopped at max_steps
  std::vector<std::string> log_tail;  // the last lines of run.log (at most 5)
  std::string resume_command;     // for a stopped run: the command that continues it
  RunHistory history;             // every stint of the run, from run.log
};

const char* to_string(RunStatus::State s);

// Throws std::runtime_error when run_dir is not a dustdem run directory.
RunStatus read_run_status(const std::string& run_dir);

}  // namespace dustdem
