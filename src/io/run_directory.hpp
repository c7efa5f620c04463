#pragma once
// The files of a run directory and every operation on them (io/ is the only code that
// touches files): its layout, the config, checkpoint names and rotation, snapshot names.
//   RUN_DIR/config.json, timeseries.csv, kinetic_pressure.csv, run.log,
//   RUN_DIR/checkpoints/ckpt_<step>.h5, RUN_DIR/snapshots/phi_<φ>.h5 (+ .xdmf), RUN_DIR/analysis/
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dustdem {

class RunDirectory {
 public:
  explicit RunDirectory(std::string path) : path_(std::move(path)) {}
  const std::string& path() const { return path_; }

  std::string config_path() const { return in("config.json"); }
  std::string timeseries_path() const { return in("timeseries.csv"); }
  std::string kinetic_pressure_path() const { return in("kinetic_pressure.csv"); }
  std::string log_path() const { return in("run.log"); }
  std::string checkpoint_path(std::int64_t step) const;
  std::string snapshot_path(double phi_mark) const;

  // A time series, checkpoints or snapshots are there.
  bool holds_results() const;
  // Removes every output of an earlier run (compress --force).
  // Removes every output of a run; `keep_log`: run.log stays (a start again continues it, so
  // the stint that stopped before its first checkpoint stays in the run's history).
  void clear_results(bool keep_log = false) const;
  // Creates the directory itself (the lock file lives in it).
  void create_root() const;
  // Creates the directory with its checkpoints/ and snapshots/ folders.
  void create_layout() const;
  void write_config(const std::string& json) const;  // atomically
  // config.json's text; nullopt if the directory has none (throws if it cannot be read).
  std::optional<std::string> read_config() const;
  // What shows that a run got past its start — any file in checkpoints/ or snapshots/ (set-aside
  // and temporary checkpoints too), an analysis, run.log lines written only after a checkpoint
  // — named in a few words; empty if none (a run stopped before its first checkpoint).
  std::string signs_of_progress() const;

  // ckpt_<step>.h5 files, newest (largest step) first; temporaries and set-aside files skipped.
  std::vector<std::string> checkpoints_newest_first() const;
  // Deletes all but the newest `count` checkpoints.
  void keep_newest_checkpoints(std::size_t count) const;
  // Removes checkpoints/.ckpt_<step>.h5.tmp.<pid> files whose writer process is gone (a crash
  // or kill during a checkpoint); returns their paths. A live writer's temporary is kept.
  std::vector<std::string> remove_stale_temporaries() const;
  // Renames an unusable checkpoint to <name>.corrupt (never deleted); returns the new name.
  std::string set_aside(const std::string& checkpoint) const;

 private:
  std::string in(const std::string& name) const;
  std::string path_;
};

}  // namespace dustdem
