#pragma once
// One writer per run directory. compress and resume hold RUN_DIR/.lock (flock, exclusive) for
// the whole run, so a second compress, resume or compress --force into the same directory is
// refused before it touches anything; analyze holds RUN_DIR/analysis.lock so that concurrent
// analyses take turns. The lock file names its holder (pid, host, start time; one key=value a
// line) for the refusal message and for dustdem status. The kernel drops the flock when the
// holder dies, however it dies, so a file that still names a pid while nobody holds it is a
// stale lock (SIGKILL, a crash, a power cut) and is taken over with a warning.
#include <stdexcept>
#include <string>

namespace dustdem {

struct LockHolder {
  long pid = 0;  // 0: the file names nobody (never taken, released cleanly, or being written)
  std::string host, since;  // since: UTC, ISO 8601
};

struct LockQuery {
  bool held = false;  // a process holds the lock now
  LockHolder holder;  // what the file says
};

// The run directory is in use by another process.
struct RunDirInUse : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class RunLock {
 public:
  // RUN_DIR/.lock, for compress and resume: throws RunDirInUse at once when another process
  // holds it (one line naming the directory and the holder's pid and host).
  static RunLock for_run(const std::string& run_dir);
  // RUN_DIR/analysis.lock, for analyze: waits until the other analysis is done.
  static RunLock for_analysis(const std::string& run_dir);

  RunLock(RunLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  RunLock& operator=(RunLock&&) = delete;
  ~RunLock();  // empties the file (a clean release names nobody) and drops the lock

 private:
  RunLock(const std::string& path, const std::string& run_dir, bool wait);
  int fd_ = -1;
};

// Whether RUN_DIR/.lock is held and by whom, without taking it (dustdem status).
LockQuery query_run_lock(const std::string& run_dir);

// Throws RunDirInUse (the message RunLock::for_run gives) when RUN_DIR/.lock is held; takes
// nothing and creates nothing (resume of a directory that may not be a run directory).
void refuse_if_in_use(const std::string& run_dir);

// The lock file's path for a run directory.
std::string run_lock_path(const std::string& run_dir);

}  // namespace dustdem
