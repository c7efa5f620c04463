// dustdem bench: engine throughput on an aggregate at the start of compression
// (every interaction on, ice, Δt = 0.1 t_c). Measures; asserts nothing.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <memory>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "app/commands.hpp"
#include "io/aggregate_file.hpp"
#include "io/checkpoint_file.hpp"
#include "run/run_config.hpp"
#include "engine/simulation.hpp"
#include "parallel/communicator.hpp"

namespace dustdem::app {

namespace {
struct BenchOptions {
  std::string input;
  std::int64_t steps = 2000;
  int threads = 0;
  bool json = false;
  double cv = 1e-7;
  bool from_checkpoint = false;
  bool scalar_pass = false;
  double skin_r1 = 0;  // > 0: this Verlet skin instead of the workload's (the trajectory does not depend on it)
};

// The workload: an aggregate at the start of compression, or a saved (compressed) state.
Simulation make_workload(const BenchOptions& o) {
  if (o.from_checkpoint) {
    CheckpointData d = read_checkpoint(o.input);
    const RunConfig cfg = RunConfig::from_json(d.config_json, o.input);
    SimulationConfig sc = cfg.simulation();
    sc.scalar_contact_pass = o.scalar_pass;
    if (o.skin_r1 > 0) {
      sc.skin_r1 = o.skin_r1;
      d.engine.ask_for_rebuild(sc.material.r1);  // the saved list is the old skin's
    }
    return Simulation(sc, std::move(d.engine));
  }
  const AggregateFile file = read_aggregate_file(o.input);
  SimulationConfig cfg;
  cfg.material = Material::from(Material::preset("ice"));
  cfg.cv = o.cv;
  cfg.kn = 0.01;
  cfg.dt_tc = 0.1;
  cfg.scalar_contact_pass = o.scalar_pass;
  if (o.skin_r1 > 0) cfg.skin_r1 = o.skin_r1;
  return Simulation(cfg, file.aggregate.positions, file.aggregate.bonds);
}
}  // namespace

void add_bench_command(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  auto* cmd = app.add_subcommand("bench", "measure engine throughput (particle-steps/s) on an aggregate");
  cmd->add_option("input", o->input, "aggregate file (.h5), or a checkpoint with --checkpoint")->required();
  cmd->add_flag("--checkpoint", o->from_checkpoint, "the input is a checkpoint: time that (compressed) state with its own settings");
  cmd->add_option("--steps", o->steps, "timed steps (after 200 warm-up steps)")->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->threads, "OpenMP threads (0: OpenMP default)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--cv", o->cv, "compression rate C_v")->check(CLI::PositiveNumber);
  cmd->add_option("--skin", o->skin_r1, "Verlet skin in units of r1 (default: the workload's: a checkpoint's own, the engine's 0.6 for an aggregate)")
      ->check(CLI::Range(1e-3, 1.999));
  cmd->add_flag("--json", o->json, "print one JSON object");
  cmd->add_flag("--scalar-kernel", o->scalar_pass, "time the scalar reference contact pass instead of the vector one");
  cmd->callback([o] {
    if (o->threads > 0) omp_set_num_threads(o->threads);
    const Communicator& comm = Communicator::world();
    Simulation sim = make_workload(*o);
    sim.keep_contact_records_on_request();  // as a production run steps (no output reads them here)
    if (comm.distributed()) sim.decompose(comm);  // under mpirun: bricks, ghosts, migration
    sim.run(200);
    sim.timers().reset();
    std::int64_t contact_steps = 0;
    comm.barrier();
    const std::int64_t bytes0 = comm.bytes_sent();
    const double comm0 = comm.seconds_in_communication();
    const auto t0 = std::chrono::steady_clock::now();
    for (std::int64_t k = 0; k < o->steps; ++k) {
      sim.step();
      contact_steps += static_cast<std::int64_t>(sim.contacts().size());  // this rank's (with the straddling ones)
    }
    comm.barrier();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double bytes_per_step = static_cast<double>(comm.max(static_cast<double>(comm.bytes_sent() - bytes0))) / static_cast<double>(o->steps);
    const double comm_s = comm.max(comm.seconds_in_communication() - comm0);
    const double imbalance = sim.decomposition() ? sim.decomposition()->imbalance() : 1.0;
    // Ghosts per own particle, the most of any rank (the halo's share of the work and the bytes).
    const double ghost_ratio =
        sim.decomposition() ? comm.max(static_cast<double>(sim.particles().size() - sim.decomposition()->n_owned()) /
                                       static_cast<double>(std::max<std::size_t>(1, sim.decomposition()->n_owned())))
                            : 0.0;
    const auto n = static_cast<double>(sim.total_particles());
    const double total_contacts = static_cast<double>(sim.total_contacts());
    const double ps = n * static_cast<double>(o->steps) / s;
    const double cs = comm.distributed() ? total_contacts * static_cast<double>(o->steps) / s : static_cast<double>(contact_steps) / s;
    const double mean_Z = 2.0 * total_contacts / n;
    const int threads = omp_get_max_threads();
    if (comm.rank() != 0) return;
    if (o->json) {
      std::string phases;
      for (int p = 0; p < static_cast<int>(Phase::Count); ++p)
        phases += fmt::format("{}\"{}\": {:.6g}", p ? ", " : "", kPhaseNames[p], sim.timers().seconds(static_cast<Phase>(p)));
      std::puts(fmt::format("{{\"n\": {}, \"steps\": {}, \"ranks\": {}, \"threads\": {}, \"seconds\": {:.6g}, "
                            "\"particle_steps_per_s\": {:.6g}, \"contact_steps_per_s\": {:.6g}, \"mean_Z\": {:.6g}, \"phi\": {:.6g}, "
                            "\"rebuilds\": {}, \"bytes_sent_per_rank_step\": {:.6g}, \"communication_seconds\": {:.6g}, "
                            "\"imbalance\": {:.6g}, \"ghosts_per_own\": {:.6g}, \"phase_seconds\": {{{}}}}}",
                            sim.total_particles(), o->steps, comm.size(), threads, s, ps, cs, mean_Z, sim.filling_factor(), sim.rebuilds(),
                            bytes_per_step, comm_s, imbalance, ghost_ratio, phases)
                    .c_str());
      return;
    }
    std::puts(fmt::format("N = {}, {} steps on {} rank(s) x {} thread(s): {:.3f} s", sim.total_particles(), o->steps, comm.size(),
                          threads, s).c_str());
    if (comm.distributed())
      std::puts(fmt::format("  most bytes sent by a rank per step {:.4g}; most time in communication {:.3f} s; imbalance {:.3f} "
                            "(max/mean own particles); ghosts per own particle {:.3f} (most of a rank)", bytes_per_step, comm_s, imbalance, ghost_ratio).c_str());
    std::puts(fmt::format("  particle-steps/s {:.4g}   contact-steps/s {:.4g}   <Z> {:.4f}   rebuilds {}", ps, cs, mean_Z, sim.rebuilds()).c_str());
    for (int p = 0; p < static_cast<int>(Phase::Count); ++p) {
      const double ph = sim.timers().seconds(static_cast<Phase>(p));
      std::puts(fmt::format("  {:<20} {:8.3f} s  {:5.1f} %  {:7.2f} ns/particle-step", kPhaseNames[p], ph, 100 * ph / s,
                            1e9 * ph / (n * static_cast<double>(o->steps))).c_str());
    }
  });
}

}  // namespace dustdem::app
