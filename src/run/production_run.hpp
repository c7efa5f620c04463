#pragma once
// A production compression run: the engine plus its observers (block averages into
// timeseries.csv, snapshots at φ milestones, periodic checkpoints), progress reports and
// clean stops on SIGINT/SIGTERM. Start with start(); continue with resume().
#include <memory>
#include <optional>
#include <string>

#include "run/run_config.hpp"

namespace dustdem {

struct RunOutcome {
  bool finished = false;   // reached φ_stop
  bool interrupted = false; // SIGINT/SIGTERM
  bool step_limit = false;  // stopped at max_steps
  double phi = 0;
  std::int64_t steps = 0;
};

// New run: refuses a RUN_DIR that holds results unless force, and one that another dustdem
// process works in (RunDirInUse, io/run_lock.hpp). Validates before any step.
RunOutcome start_run(const RunConfig& config, bool force, const std::string& note = {});  // note: logged first
struct ResumeOptions {
  std::optional<double> phi_stop;  // given: new φ_stop (validated like compress's)
  std::int64_t max_steps = -1;  // ≥ 0: new step limit (0: none)
  int threads = -1;             // ≥ 0: new thread count
  std::optional<double> skin_r1;  // given: new Verlet skin (speed only: the trajectory does not depend on it)
  std::string program_version;  // the running binary's (config.json of a run started again)
};
// Continue from the newest valid checkpoint in run_dir. A run directory with config.json and no
// sign of progress (RunDirectory::signs_of_progress: stopped before its first checkpoint)
// starts again from step 0 as config.json says; one without checkpoints but with progress is
// refused and left as it is.
RunOutcome resume_run(const std::string& run_dir, const ResumeOptions& options);

}  // namespace dustdem
