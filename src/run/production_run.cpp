#include "run/production_run.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "io/aggregate_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/posix_file.hpp"
#include "io/run_directory.hpp"
#include "io/run_lock.hpp"
#include "io/run_log.hpp"
#include "io/snapshot_file.hpp"
#include "io/timeseries_csv.hpp"
#include "io/xdmf_file.hpp"
#include "run/block_averager.hpp"
#include "run/snapshot_content.hpp"
#include "parallel/communicator.hpp"
#include "util/machine.hpp"
#include "util/shell_quote.hpp"

namespace dustdem {

namespace {

std::atomic<int> g_stop_signal{0};
extern "C" void on_stop_signal(int sig) { g_stop_signal.store(sig); }

// Installs the SIGINT/SIGTERM/SIGUSR1 handlers for the lifetime of a run. SIGUSR1 is the one
// Open MPI's mpirun forwards to the ranks and then exits with their status (0); on SIGTERM it
// signals the ranks too but reports the job as terminated (exit 1) whatever they do.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    old_int_ = std::signal(SIGINT, on_stop_signal);
    old_term_ = std::signal(SIGTERM, on_stop_signal);
    old_usr1_ = std::signal(SIGUSR1, on_stop_signal);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
    std::signal(SIGUSR1, old_usr1_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  void (*old_int_)(int) = SIG_DFL;
  void (*old_term_)(int) = SIG_DFL;
  void (*old_usr1_)(int) = SIG_DFL;
};

// Under mpirun every rank runs this loop in step (the engine's observers are collective);
// only rank 0 writes files and logs. The decisions that rest on a clock or a signal — stop,
// checkpoint, progress line — are taken together (Agreement), so no rank steps alone.
class Run {
 public:
  Run(RunConfig cfg, Simulation sim, std::optional<TimeSeriesCsv> csv, std::optional<TimeSeriesCsv> kinetic_csv,
      std::int64_t next_snapshot, const BlockSums* partial)
      : cfg_(std::move(cfg)), sim_(std::move(sim)), csv_(std::move(csv)), kinetic_csv_(std::move(kinetic_csv)), averager_(cfg_.block_steps(), cfg_.sample_every),
        next_snapshot_(next_snapshot) {
    if (partial) averager_.restore(*partial);
    sim_.keep_contact_records_on_request();  // asked for below, before each step an output follows
  }

  RunOutcome loop() {
    StopSignals signals;
    const auto t0 = std::chrono::steady_clock::now();
    auto last_ckpt = t0, last_progress = t0;
    const std::int64_t first_step = sim_.step_count();
    const double phi0 = sim_.filling_factor();
    RunOutcome out;
    sim_.timers().reset();
    std::int64_t checkpointed = -1;  // the step of the loop's last checkpoint
    bool stopped = false;            // a stop was agreed, and its one step more taken (below)
    while (sim_.filling_factor() < cfg_.phi_stop) {
      if (cfg_.max_steps > 0 && sim_.step_count() >= cfg_.max_steps) { out.step_limit = true; break; }
      if (stopped) { out.interrupted = true; break; }  // after φ_stop and the step limit: they end it first
      const auto now = std::chrono::steady_clock::now();
      const bool ckpt_due = std::chrono::duration<double>(now - last_ckpt).count() >= 60.0 * cfg_.checkpoint_minutes;
      const bool progress_due = std::chrono::duration<double>(now - last_progress).count() >= cfg_.progress_seconds;
      const int agreed = agree((g_stop_signal.load() != 0 ? kStop : 0) | (ckpt_due ? kCheckpoint : 0) | (progress_due ? kProgress : 0));
      // A stop takes this one step more, so that the checkpoint it writes follows a step that
      // kept its contact records, like every checkpoint and snapshot (Simulation::record_contacts_in_next_step).
      stopped = (agreed & kStop) != 0;
      if (stopped || (agreed & kCheckpoint) || output_follows_next_step()) sim_.record_contacts_in_next_step();
      sim_.step();
      auto timer = sim_.timers().time(Phase::Observers);
      if (auto row = averager_.observe(sim_)) {
        if (csv_) csv_->append(column_values(kTimeSeriesColumns, *row));
        if (kinetic_csv_) kinetic_csv_->append(column_values(kKineticPressureColumns, *row));
      }
      bool milestone = false;
      while (next_snapshot_ < static_cast<std::int64_t>(cfg_.snapshot_phi.size()) &&
             sim_.filling_factor() >= cfg_.snapshot_phi[static_cast<std::size_t>(next_snapshot_)]) {
        write_snapshot_now(cfg_.snapshot_phi[static_cast<std::size_t>(next_snapshot_)]);
        ++next_snapshot_;
        milestone = true;
      }
      if (milestone || (agreed & kCheckpoint)) {
        checkpoint();
        checkpointed = sim_.step_count();
        last_ckpt = std::chrono::steady_clock::now();
      }
      if (agreed & kProgress) {
        progress(t0, first_step, phi0);
        last_progress = now;
      }
    }
    // The last state, unless the loop has just written it (a second write of the same file
    // would only lengthen a stop that mpirun may cut short).
    if (sim_.step_count() != checkpointed) checkpoint();
    out.finished = !out.interrupted && !out.step_limit;
    out.phi = sim_.filling_factor();
    out.steps = sim_.step_count();
    summary(t0, first_step);
    if (out.interrupted)
      spdlog::info("stopped by signal {} at step {} (phi = {:.5f}); continue with: dustdem resume {}", g_stop_signal.load(),
                   sim_.step_count(), out.phi, shell_quote(cfg_.run_dir));
    else if (out.step_limit)
      spdlog::info("stopped at the step limit {} (phi = {:.5f}); continue with: dustdem resume {} --max-steps N", cfg_.max_steps,
                   out.phi, shell_quote(cfg_.run_dir));
    else
      spdlog::info("reached phi_stop = {} at step {} (phi = {:.5f})", cfg_.phi_stop, sim_.step_count(), out.phi);
    return out;
  }

 private:
  static constexpr int kStop = 1, kCheckpoint = 2, kProgress = 4;
  // A signal on any rank stops all; rank 0's clock times checkpoints and progress lines.
  int agree(int mine) const {
    const Communicator& comm = Communicator::world();
    if (!comm.distributed()) return mine;
    if (comm.rank() != 0) mine &= kStop;
    const auto all = comm.all_gather(std::vector<std::int64_t>{mine});
    int flags = 0;
    for (const auto f : all) flags |= static_cast<int>(f);
    return flags;
  }
  static bool writer() { return Communicator::world().rank() == 0; }

  // After the next step: a snapshot's φ, φ_stop or the step limit (the loop's end and its checkpoint).
  bool output_follows_next_step() const {
    if (cfg_.max_steps > 0 && sim_.step_count() + 1 >= cfg_.max_steps) return true;
    const double phi = sim_.filling_factor_after_next_step();
    return phi >= cfg_.phi_stop || (next_snapshot_ < static_cast<std::int64_t>(cfg_.snapshot_phi.size()) &&
                                    phi >= cfg_.snapshot_phi[static_cast<std::size_t>(next_snapshot_)]);
  }

  void write_snapshot_now(double phi_mark) {
    const std::string path = RunDirectory(cfg_.run_dir).snapshot_path(phi_mark);
    const SnapshotData snap = snapshot_of(sim_, cfg_.program_version);  // collective under mpirun
    if (!writer()) return;
    write_snapshot(path, snap);
    update_run_xdmf(cfg_.run_dir);
    spdlog::info("snapshot {} (phi = {:.5f}, step {})", path, sim_.filling_factor(), sim_.step_count());
  }

  void checkpoint() {
    CheckpointData d;
    d.engine = sim_.export_state();  // collective under mpirun: the whole state, by id
    if (!writer()) return;
    d.block = averager_.partial();
    d.next_snapshot = next_snapshot_;
    d.timeseries_bytes = csv_->sync();
    d.kinetic_bytes = kinetic_csv_->sync();
    d.config_json = cfg_.to_json();
    d.program_version = cfg_.program_version;
    const RunDirectory dir(cfg_.run_dir);
    write_checkpoint(dir.checkpoint_path(sim_.step_count()), d);
    dir.keep_newest_checkpoints(2);
  }

  void progress(std::chrono::steady_clock::time_point t0, std::int64_t first_step, double phi0) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double steps = static_cast<double>(sim_.step_count() - first_step);
    const double rate = steps / wall, phi = sim_.filling_factor();
    // φ grows as exp(6 C_v t/t_c): steps left = ln(φ_stop/φ) t_c/(6 C_v Δt).
    const double left = std::log(cfg_.phi_stop / phi) / (6 * cfg_.cv * cfg_.dt_tc);
    const StepSums sums = sim_.sums();  // collective under mpirun
    const double P = (sums.virial_jkr + sums.virial_damp + 2 * sim_.peculiar_kinetic_energy()) / (3 * std::pow(sim_.box_length(), 3));
    const auto n = static_cast<double>(sim_.total_particles());
    const double Z = 2.0 * static_cast<double>(sim_.total_contacts()) / n;
    if (!writer()) return;
    const auto* dd = sim_.decomposition();
    spdlog::info("step {} phi {:.5f} P {:.4g} Pa Z {:.4f} | {:.4g} steps/s {:.4g} particle-steps/s | ETA {:.1f} h{}", sim_.step_count(),
                 phi, P, Z, rate, rate * n, left / rate / 3600,
                 dd ? fmt::format(" | {} ranks, imbalance {:.3f}, migrations {}", dd->comm().size(), dd->imbalance(), dd->migrations())
                    : std::string());
    if (isatty(fileno(stderr))) {
      const double frac = std::clamp(std::log(phi / phi0) / std::log(cfg_.phi_stop / phi0), 0.0, 1.0);
      const int filled = static_cast<int>(40 * frac);
      std::fprintf(stderr, "[%s%s] %5.1f %%\r", std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(40 - filled), ' ').c_str(), 100 * frac);
    }
  }

  void summary(std::chrono::steady_clock::time_point t0, std::int64_t first_step) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double steps = static_cast<double>(sim_.step_count() - first_step);
    if (!writer()) return;
    spdlog::info("{} steps in {:.2f} s: {:.4g} particle-steps/s on {} rank(s) x {} thread(s)", sim_.step_count() - first_step, wall,
                 steps * static_cast<double>(sim_.total_particles()) / wall, Communicator::world().size(), omp_get_max_threads());
    for (int p = 0; p < static_cast<int>(Phase::Count); ++p)
      spdlog::info("  {:<20} {:8.3f} s", kPhaseNames[p], sim_.timers().seconds(static_cast<Phase>(p)));
  }

  RunConfig cfg_;
  Simulation sim_;
  std::optional<TimeSeriesCsv> csv_, kinetic_csv_;  // rank 0's
  BlockAverager averager_;
  std::int64_t next_snapshot_;
};

}  // namespace

namespace {

// Each start of a run (compress, resume, start again) names its machine in run.log, so that a
// run chained over several machines and sessions says where and how each stint ran
// (dustdem status lists the stints: run/run_history.hpp).
void log_machine(const std::string& version) {
  spdlog::info("machine: host {}; CPU {}; {} rank(s) x {} thread(s); dustdem {}", host_name(), cpu_model(), Communicator::world().size(),
               omp_get_max_threads(), version.empty() ? "(version not given)" : version);
}

// start_run, with the run directory's lock taken here or (`held`) already by the caller.
RunOutcome start_run_locked(const RunConfig& config, bool force, const std::string& note, const RunLock* held, bool keep_log = false) {
  config.validate();
  const RunDirectory dir(config.run_dir);
  const AggregateFile agg = read_aggregate_file(config.aggregate);
  if (config.n > 0 && (config.n != static_cast<std::int64_t>(agg.aggregate.positions.size()) || config.seed != agg.aggregate.seed))
    throw std::invalid_argument(fmt::format("{}: holds {} monomers of seed {}, but the run was made from {} of seed {}: not its aggregate",
                                            config.aggregate, agg.aggregate.positions.size(), agg.aggregate.seed, config.n, config.seed));
  RunConfig cfg = config;
  cfg.n = static_cast<std::int64_t>(agg.aggregate.positions.size());
  cfg.seed = agg.aggregate.seed;
  if (std::fabs(cfg.material.radius - agg.aggregate.radius) > 1e-12 * agg.aggregate.radius)
    throw std::invalid_argument(fmt::format("material radius {} m does not match the radius {} m of {}", cfg.material.radius,
                                            agg.aggregate.radius, config.aggregate));
  if (cfg.threads > 0) omp_set_num_threads(cfg.threads);
  // Validates before any step; a refusal (overlap, a bond not touching, a bad material) names the file.
  Simulation sim = [&] {
    try {
      return Simulation(cfg.simulation(), agg.aggregate.positions, agg.aggregate.bonds);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("{}: {}", config.aggregate, e.what()));
    }
  }();
  cfg.apply_start(sim.filling_factor());
  const Communicator& comm = Communicator::world();
  if (comm.rank() != 0) {  // the files are rank 0's; this rank only steps its share
    comm.barrier();        // rank 0 has made the run directory (or failed, and stopped every rank)
    sim.decompose(comm);
    Run run(cfg, std::move(sim), std::nullopt, std::nullopt, 0, nullptr);
    return run.loop();
  }
  // Everything above only read the aggregate: a refused run creates nothing.
  dir.create_root();
  std::optional<RunLock> own_lock;  // before anything in the directory is looked at or removed
  if (!held) own_lock.emplace(RunLock::for_run(config.run_dir));
  if (dir.holds_results() && !force)
    throw std::runtime_error(fmt::format("{}: run directory already holds results (use --force to overwrite)", config.run_dir));
  if (force) dir.clear_results(keep_log);
  dir.create_layout();
  dir.write_config(cfg.to_json());
  RunLog log(dir.log_path());
  return log.record_failure([&] {
    if (!note.empty()) spdlog::warn("{}", note);
    spdlog::info("dustdem {}: compressing {} ({} monomers, seed {}) into {}{}", cfg.program_version, cfg.aggregate, cfg.n, cfg.seed,
                 cfg.run_dir, comm.distributed() ? fmt::format(" on {} ranks", comm.size()) : std::string());
    const Material& m = sim.config().material;
    spdlog::info("material {}: t_c = {:.4g} s, F_c = {:.4g} N; dt = {} t_c, k_n = {}, C_v = {}, phi {:.5g} -> {}", m.in.name, m.tc, m.Fc,
                 cfg.dt_tc, cfg.kn, cfg.cv, sim.filling_factor(), cfg.phi_stop);
    log_machine(cfg.program_version);
    comm.barrier();
    if (comm.distributed()) sim.decompose(comm);
    Run run(cfg, std::move(sim), TimeSeriesCsv::create(dir.timeseries_path(), column_names(kTimeSeriesColumns)),
            TimeSeriesCsv::create(dir.kinetic_pressure_path(), column_names(kKineticPressureColumns)), 0, nullptr);
    return run.loop();
  });
}

}  // namespace

RunOutcome start_run(const RunConfig& config, bool force, const std::string& note) { return start_run_locked(config, force, note, nullptr); }

namespace {

void remove_stale_temporaries(const RunDirectory& dir) {
  for (const auto& stale : dir.remove_stale_temporaries())
    spdlog::info("removed {}: a temporary checkpoint left by a writer that is gone", stale);
}

// The newest usable checkpoint of the run directory (corrupt ones set aside), read.
std::pair<std::string, CheckpointData> newest_checkpoint(const RunDirectory& dir, const std::string& run_dir) {
  remove_stale_temporaries(dir);
  const auto candidates = dir.checkpoints_newest_first();
  for (const auto& path : candidates) {
    try {
      return {path, read_checkpoint(path)};
    } catch (const CheckpointSchemaError&) {
      throw;  // a valid checkpoint of another version: refuse, and leave it where it is
    } catch (const FileUnavailable&) {
      throw;  // in use by another program, or no permission: not corrupt, leave it where it is
    } catch (const std::exception& e) {
      // Set aside (never deleted) so that "keep the last two" counts only usable checkpoints.
      const std::string aside = dir.set_aside(path);
      spdlog::warn("skipping unusable checkpoint ({}); renamed to {}", e.what(), aside);
    }
  }
  throw std::runtime_error(fmt::format("{}: no valid checkpoint (all {} are corrupt)", run_dir, candidates.size()));
}

// The run from a checkpoint: on one process, or — under mpirun — on every rank (each reads
// the checkpoint rank 0 chose; the state is by id, so any rank count resumes it).
// The run's configuration as saved, with what a resume may change.
RunConfig resumed_config(RunConfig cfg, const std::string& run_dir, const ResumeOptions& options) {
  cfg.run_dir = run_dir;
  if (options.phi_stop) cfg.phi_stop = *options.phi_stop;
  if (options.max_steps >= 0) cfg.max_steps = options.max_steps;
  if (options.threads >= 0) cfg.threads = options.threads;
  if (options.skin_r1) cfg.skin_r1 = *options.skin_r1;
  return cfg;
}

RunOutcome resume_from(const std::string& run_dir, const ResumeOptions& options, const std::string& used, CheckpointData data) {
  const Communicator& comm = Communicator::world();
  const RunConfig saved = RunConfig::from_json(data.config_json, used);
  RunConfig cfg = resumed_config(saved, run_dir, options);
  cfg.validate();
  if (cfg.threads > 0) omp_set_num_threads(cfg.threads);
  if (cfg.skin_r1 != saved.skin_r1) data.engine.ask_for_rebuild(cfg.material.radius);  // the saved list is the old skin's
  Simulation sim(cfg.simulation(), std::move(data.engine));
  if (comm.distributed()) sim.decompose(comm);
  spdlog::info("resuming {} from {} (step {}, phi = {:.5f}) to phi_stop = {}{}", run_dir, used, sim.step_count(), sim.filling_factor(),
               cfg.phi_stop, comm.distributed() ? fmt::format(" on {} ranks", comm.size()) : std::string());
  log_machine(options.program_version);
  std::optional<TimeSeriesCsv> csv, kinetic_csv;
  if (comm.rank() == 0) {
    const RunDirectory dir(run_dir);
    csv.emplace(TimeSeriesCsv::reopen(dir.timeseries_path(), data.timeseries_bytes));
    kinetic_csv.emplace(TimeSeriesCsv::reopen(dir.kinetic_pressure_path(), data.kinetic_bytes));
  }
  Run run(cfg, std::move(sim), std::move(csv), std::move(kinetic_csv), data.next_snapshot, &data.block);
  return run.loop();
}

// The run of config.json (`json`) from step 0, its outputs replaced, with the resume's options
// applied as a resume applies them; rank 0 holds the directory's lock (`held`).
RunOutcome start_again(const RunDirectory& dir, const std::string& json, const ResumeOptions& options, const RunLock* held) {
  RunConfig cfg = resumed_config(RunConfig::from_json(json, dir.config_path()), dir.path(), options);
  if (!options.program_version.empty()) cfg.program_version = options.program_version;
  return start_run_locked(cfg, true,
                          fmt::format("resume {}: no checkpoint yet (the run stopped before its first one): it starts again from step 0 "
                                      "as {} describes it", dir.path(), dir.config_path()),
                          held, true);
}

// What rank 0 broadcasts instead of a checkpoint path when the run starts again: a NUL (no
// path holds one), then config.json's text (read once, on rank 0, before it is rewritten).
constexpr char kStartAgain = '\0';

}  // namespace

RunOutcome resume_run(const std::string& run_dir, const ResumeOptions& options) {
  const Communicator& comm = Communicator::world();
  const RunDirectory dir(run_dir);
  if (comm.rank() != 0) {  // rank 0 holds the lock and picks the checkpoint; this rank reads the one it names
    const std::string used = comm.broadcast_from_0(std::string());
    if (!used.empty() && used.front() == kStartAgain) return start_again(dir, used.substr(1), options, nullptr);
    return resume_from(run_dir, options, used, read_checkpoint(used));
  }
  if (dir.checkpoints_newest_first().empty()) {
    refuse_if_in_use(run_dir);  // a run that has not checkpointed yet is in use, not "without checkpoints"
    const std::optional<std::string> config = dir.read_config();
    if (!config) throw std::runtime_error(fmt::format("{}: no checkpoints to resume from, and no config.json: not a run directory", run_dir));
    // A run stopped (killed, or the machine lost) before its first checkpoint: config.json
    // says how it was started, so it starts again from step 0 rather than leaving a directory
    // that neither resume nor compress (without --force) would take — but only if nothing
    // shows that it got further (then its outputs are not ours to delete).
    const RunLock lock = RunLock::for_run(run_dir);
    remove_stale_temporaries(dir);  // a first checkpoint cut off by the kill
    if (const std::string progress = dir.signs_of_progress(); !progress.empty())
      throw std::runtime_error(fmt::format("{}: no checkpoint to resume from, yet {}: not started again from step 0, which would "
                                           "delete it (dustdem compress … --force starts afresh)", run_dir, progress));
    comm.broadcast_from_0(kStartAgain + *config);
    return start_again(dir, *config, options, &lock);
  }
  const RunLock lock = RunLock::for_run(run_dir);
  RunLog log(dir.log_path());  // before the checkpoints are read: a fallback is logged there too
  // Opens the stint in run.log (run/run_history.cpp): what follows until "resuming", a set-aside
  // checkpoint or an error that ends this start, is this start's, not the previous process's.
  spdlog::info("resume {}: opening the newest valid checkpoint", run_dir);
  return log.record_failure([&] {
    auto [used, data] = newest_checkpoint(dir, run_dir);
    comm.broadcast_from_0(used);
    return resume_from(run_dir, options, used, std::move(data));
  });
}

}  // namespace dustdem
