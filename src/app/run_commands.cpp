// dustdem compress / resume: production runs (MODEL §6-§8). The options are only parsed
// here; RunConfig::validate checks them all, in one place.
#include <memory>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "app/commands.hpp"
#include "app/material_options.hpp"
#include "dustdem_version.hpp"
#include "io/aggregate_file.hpp"
#include "run/production_run.hpp"

namespace dustdem::app {

namespace {

struct CompressOptions {
  RunConfig run;
  MaterialOptions material;
  std::string snapshot_phi;  // as given; parse_phi_list
  bool force = false;
};

void add_run_options(CLI::App& cmd, RunConfig& r) {
  cmd.add_option("--phi-stop", r.phi_stop, "stop when the filling factor reaches this value");
  cmd.add_option("--threads", r.threads, "OpenMP threads (0: OpenMP default)")->check(CLI::NonNegativeNumber);
  cmd.add_option("--max-steps", r.max_steps, "stop (resumably) after this many steps in all (0: no limit)")->check(CLI::NonNegativeNumber);
  cmd.add_option("--checkpoint-minutes", r.checkpoint_minutes, "wall time between checkpoints");
  cmd.add_option("--progress-seconds", r.progress_seconds, "wall time between progress lines");
}

}  // namespace

void add_compress_command(CLI::App& app) {
  auto o = std::make_shared<CompressOptions>();
  auto* cmd = app.add_subcommand("compress", "compress an aggregate in a shrinking periodic box (MODEL §6)");
  cmd->add_option("aggregate", o->run.aggregate, "aggregate file (.h5) from dustdem aggregate")->required();
  cmd->add_option("-o,--output", o->run.run_dir, "run directory")->required();
  o->material.add_to(*cmd, /*name_positional=*/false);
  cmd->add_option("--cv", o->run.cv, "compression rate C_v: dL/dt = -2 C_v L / t_c");
  cmd->add_option("--kn", o->run.kn, "normal damping coefficient k_n (MODEL §3)");
  cmd->add_option("--dt", o->run.dt_tc, "time step in units of t_c");
  cmd->add_option("--skin", o->run.skin_r1, "neighbour-list skin in units of r1");
  cmd->add_option("--initial-bonds", o->run.initial_bonds,
                  "touching: bonds start at d = 2 r1 as built (MODEL §6.5); equilibrium: at d = 2 r1 - delta0")
      ->check(CLI::IsMember({"touching", "equilibrium"}));
  cmd->add_option("--average-window", o->run.average_window_tc, "averaging block in units of t_c");
  cmd->add_option("--sample-every", o->run.sample_every, "steps between samples of the block averages (1-10)");
  cmd->add_option("--snapshot-phi", o->snapshot_phi,
                  "filling factors at which snapshots are written, comma-separated (sorted; \"\": none)");
  add_run_options(*cmd, o->run);
  cmd->add_flag("--force", o->force, "overwrite a run directory that already holds results");
  cmd->callback([o, cmd] {
    RunConfig cfg = o->run;
    cfg.program_version = kVersion;
    if (cmd->count("--snapshot-phi") > 0) cfg.snapshot_phi = parse_phi_list(o->snapshot_phi);
    cfg.validate();  // before the aggregate is read: a bad option is named first
    bool material_given = false;
    for (const char* opt : {"--material", "--gamma", "--young", "--poisson", "--density", "--radius", "--xi-crit", "--twist-convention", "--exact-tc"})
      material_given = material_given || cmd->count(opt) > 0;
    cfg.material = material_given ? o->material.resolve().in : read_aggregate_file(cfg.aggregate).material;
    Material::from(cfg.material);  // validate
    start_run(cfg, o->force);
  });
}

void add_resume_command(CLI::App& app) {
  auto run_dir = std::make_shared<std::string>();
  auto opts = std::make_shared<ResumeOptions>();
  auto* cmd = app.add_subcommand("resume", "continue a run from its newest valid checkpoint");
  cmd->add_option("run_dir", *run_dir, "run directory")->required();
  cmd->add_option("--phi-stop", opts->phi_stop, "new stopping filling factor (checked as compress checks it)");
  cmd->add_option("--max-steps", opts->max_steps, "new step limit (0: none)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", opts->threads, "OpenMP threads")->check(CLI::NonNegativeNumber);
  cmd->add_option("--skin", opts->skin_r1, "new Verlet skin in units of r1 (speed only: the trajectory does not depend on it)");
  // Accepted only to refuse them clearly: a resumed run keeps its physics.
  auto physics = std::make_shared<std::vector<std::string>>();
  for (const char* opt : {"--cv", "--kn", "--dt", "--material", "--gamma", "--young", "--poisson", "--density", "--radius",
                          "--xi-crit", "--initial-bonds", "--average-window", "--sample-every", "--snapshot-phi"})
    cmd->add_option(opt, *physics, "not allowed: changes the physics or outputs of a resumed run")->group("");
  cmd->callback([run_dir, opts, physics, cmd] {
    for (const char* opt : {"--cv", "--kn", "--dt", "--material", "--gamma", "--young", "--poisson", "--density", "--radius",
                            "--xi-crit", "--initial-bonds", "--average-window", "--sample-every", "--snapshot-phi"})
      if (cmd->count(opt) > 0)
        throw std::invalid_argument(fmt::format("resume: {} would change the physics of a resumed run; start a new run with "
                                                "dustdem compress instead", opt));
    opts->program_version = kVersion;
    resume_run(*run_dir, *opts);
  });
}

}  // namespace dustdem::app
