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
#include "util/shell_quote.hpp"

namespace dustdem {

namespace {

std::atomic<int> g_stop_signal{0};
extern "C" void on_stop_signal(int sig) { g_stop_signal.store(sig); }

// Installs the SIGINT/SIGTERM handlers for the lifetime of a run.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    old_int_ = std::signal(SIGINT, on_stop_signal);
    old_term_ = std::signal(SIGTERM, on_stop_signal);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  void (*old_int_)(int) = SIG_DFL;
  void (*old_term_)(int) = SIG_DFL;
};

class Run {
 public:
  Run(RunConfig cfg, Simulation sim, TimeSeriesCsv csv, TimeSeriesCsv kinetic_csv, std::int64_t next_snapshot, const BlockSums* partial)
      : cfg_(std::move(cfg)), sim_(std::move(sim)), csv_(std::move(csv)), kinetic_csv_(std::move(kinetic_csv)), averager_(cfg_.block_steps(), cfg_.sample_every),
        next_snapshot_(next_snapshot) {
    if (partial) averager_.restore(*partial);
  }

  RunOutcome loop() {
    StopSignals signals;
    const auto t0 = std::chrono::steady_clock::now();
    auto last_ckpt = t0, last_progress = t0;
    const std::int64_t first_step = sim_.step_count();
    const double phi0 = sim_.filling_factor();
    RunOutcome out;
    sim_.timers().reset();
    while (sim_.filling_factor() < cfg_.phi_stop) {
      if (cfg_.max_steps > 0 && sim_.step_count() >= cfg_.max_steps) { out.step_limit = true; break; }
      if (g_stop_signal.load() != 0) { out.interrupted = true; break; }
      sim_.step();
      auto timer = sim_.timers().time(Phase::Observers);
      if (auto row = averager_.observe(sim_)) {
        csv_.append(column_values(kTimeSeriesColumns, *row));
        kinetic_csv_.append(column_values(kKineticPressureColumns, *row));
      }
      bool milestone = false;
      while (next_snapshot_ < static_cast<std::int64_t>(cfg_.snapshot_phi.size()) &&
             sim_.filling_factor() >= cfg_.snapshot_phi[static_cast<std::size_t>(next_snapshot_)]) {
        write_snapshot_now(cfg_.snapshot_phi[static_cast<std::size_t>(next_snapshot_)]);
        ++next_snapshot_;
        milestone = true;
      }
      const auto now = std::chrono::steady_clock::now();
      if (milestone || std::chrono::duration<double>(now - last_ckpt).count() >= 60.0 * cfg_.checkpoint_minutes) {
        checkpoint();
        last_ckpt = std::chrono::steady_clock::now();
      }
      if (std::chrono::duration<double>(now - last_progress).count() >= cfg_.progress_seconds) {
        progress(t0, first_step, phi0);
        last_progress = now;
      }
    }
    checkpoint();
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
  void write_snapshot_now(double phi_mark) {
    const std::string path = RunDirectory(cfg_.run_dir).snapshot_path(phi_mark);
    write_snapshot(path, snapshot_of(sim_, cfg_.program_version));
    update_run_xdmf(cfg_.run_dir);
    spdlog::info("snapshot {} (phi = {:.5f}, step {})", path, sim_.filling_factor(), sim_.step_count());
  }

  void checkpoint() {
    CheckpointData d;
    d.engine = sim_.export_state();
    d.block = averager_.partial();
    d.next_snapshot = next_snapshot_;
    d.timeseries_bytes = csv_.sync();
    d.kinetic_bytes = kinetic_csv_.sync();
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
    const double P = (sim_.sums().virial_jkr + sim_.sums().virial_damp + 2 * sim_.peculiar_kinetic_energy()) /
                     (3 * std::pow(sim_.box_length(), 3));
    spdlog::info("step {} phi {:.5f} P {:.4g} Pa Z {:.4f} | {:.4g} steps/s {:.4g} particle-steps/s | ETA {:.1f} h", sim_.step_count(),
                 phi, P, 2.0 * static_cast<double>(sim_.contacts().size()) / static_cast<double>(sim_.particles().size()), rate,
                 rate * static_cast<double>(sim_.particles().size()), left / rate / 3600);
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
    spdlog::info("{} steps in {:.2f} s: {:.4g} particle-steps/s on {} thread(s)", sim_.step_count() - first_step, wall,
                 steps * static_cast<double>(sim_.particles().size()) / wall, omp_get_max_threads());
    for (int p = 0; p < static_cast<int>(Phase::Count); ++p)
      spdlog::info("  {:<20} {:8.3f} s", kPhaseNames[p], sim_.timers().seconds(static_cast<Phase>(p)));
  }

  RunConfig cfg_;
  Simulation sim_;
  TimeSeriesCsv csv_, kinetic_csv_;
  BlockAverager averager_;
  std::int64_t next_snapshot_;
};

}  // namespace

RunOutcome start_run(const RunConfig& config, bool force) {
  config.validate();
  const RunDirectory dir(config.run_dir);
  const AggregateFile agg = read_aggregate_file(config.aggregate);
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
  // Everything above only read the aggregate: a refused run creates nothing.
  dir.create_root();
  const RunLock lock = RunLock::for_run(config.run_dir);  // before anything in the directory is looked at or removed
  if (dir.holds_results() && !force)
    throw std::runtime_error(fmt::format("{}: run directory already holds results (use --force to overwrite)", config.run_dir));
  if (force) dir.clear_results();
  dir.create_layout();
  dir.write_config(cfg.to_json());
  RunLog log(dir.log_path());
  return log.record_failure([&] {
    spdlog::info("dustdem {}: compressing {} ({} monomers, seed {}) into {}", cfg.program_version, cfg.aggregate, cfg.n, cfg.seed,
                 cfg.run_dir);
    const Material& m = sim.config().material;
    spdlog::info("material {}: t_c = {:.4g} s, F_c = {:.4g} N; dt = {} t_c, k_n = {}, C_v = {}, phi {:.5g} -> {}", m.in.name, m.tc, m.Fc,
                 cfg.dt_tc, cfg.kn, cfg.cv, sim.filling_factor(), cfg.phi_stop);
    Run run(cfg, std::move(sim), TimeSeriesCsv::create(dir.timeseries_path(), column_names(kTimeSeriesColumns)),
            TimeSeriesCsv::create(dir.kinetic_pressure_path(), column_names(kKineticPressureColumns)), 0, nullptr);
    return run.loop();
  });
}

namespace {

// resume_run under the run-directory lock, with run.log open.
RunOutcome resume_locked(const std::string& run_dir, const ResumeOptions& options) {
  const RunDirectory dir(run_dir);
  for (const auto& stale : dir.remove_stale_temporaries())
    spdlog::info("removed {}: a temporary checkpoint left by a writer that is gone", stale);
  const auto candidates = dir.checkpoints_newest_first();
  std::optional<CheckpointData> data;
  std::string used;
  for (const auto& path : candidates) {
    try {
      data = read_checkpoint(path);
      used = path;
      break;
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
  if (!data) throw std::runtime_error(fmt::format("{}: no valid checkpoint (all {} are corrupt)", run_dir, candidates.size()));
  RunConfig cfg = RunConfig::from_json(data->config_json, used);
  cfg.run_dir = run_dir;
  if (options.phi_stop) cfg.phi_stop = *options.phi_stop;
  if (options.max_steps >= 0) cfg.max_steps = options.max_steps;
  if (options.threads >= 0) cfg.threads = options.threads;
  cfg.validate();
  if (cfg.threads > 0) omp_set_num_threads(cfg.threads);
  Simulation sim(cfg.simulation(), std::move(data->engine));
  spdlog::info("resuming {} from {} (step {}, phi = {:.5f}) to phi_stop = {}", run_dir, used, sim.step_count(), sim.filling_factor(),
               cfg.phi_stop);
  auto csv = TimeSeriesCsv::reopen(dir.timeseries_path(), data->timeseries_bytes);
  auto kinetic_csv = TimeSeriesCsv::reopen(dir.kinetic_pressure_path(), data->kinetic_bytes);
  Run run(cfg, std::move(sim), std::move(csv), std::move(kinetic_csv), data->next_snapshot, &data->block);
  return run.loop();
}

}  // namespace

RunOutcome resume_run(const std::string& run_dir, const ResumeOptions& options) {
  const RunDirectory dir(run_dir);
  if (dir.checkpoints_newest_first().empty()) {
    refuse_if_in_use(run_dir);  // a run that has not checkpointed yet is in use, not "without checkpoints"
    throw std::runtime_error(fmt::format("{}: no checkpoints to resume from", run_dir));
  }
  const RunLock lock = RunLock::for_run(run_dir);
  RunLog log(dir.log_path());  // before the checkpoints are read: a fallback is logged there too
  return log.record_failure([&] { return resume_locked(run_dir, options); });
}

}  // namespace dustdem
