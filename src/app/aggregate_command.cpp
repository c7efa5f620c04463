#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "aggregate/aggregate.hpp"
#include "aggregate/structure.hpp"
#include "app/commands.hpp"
#include "app/material_options.hpp"
#include "dustdem_version.hpp"
#include "io/aggregate_file.hpp"
#include "io/atomic_write.hpp"
#include "io/snapshot_file.hpp"
#include "io/xdmf_file.hpp"

namespace dustdem::app {

namespace {

struct AggregateOptions {
  std::int64_t n = 1024;
  std::uint64_t seed = 1;
  std::string type = "bcca";
  std::string output;
  bool force = false;
  MaterialOptions material;
};

void log_report(const StructureReport& r, double r1) {
  spdlog::info("N = {}, bonds = {}", r.n, r.bonds);
  spdlog::info("radius of gyration R_g = {:.4g} r1, characteristic radius sqrt(5/3) R_g = {:.4g} r1",
               r.radius_of_gyration / r1, r.characteristic_radius / r1);
  spdlog::info("maximum extent (x, y, z) = ({:.4g}, {:.4g}, {:.4g}) r1", r.extent.x / r1, r.extent.y / r1, r.extent.z / r1);
  spdlog::info("fractal dimension D_f = {:.3f}, prefactor k0 = {:.3f}", r.fractal_dimension, r.fractal_prefactor);
}

}  // namespace

void add_aggregate_command(CLI::App& app) {
  auto o = std::make_shared<AggregateOptions>();
  auto* cmd = app.add_subcommand("aggregate", "build a ballistic aggregate (MODEL §9) and write it as HDF5");
  cmd->add_option("--n", o->n, "number of monomers (BCCA: a power of two)")->required();
  cmd->add_option("--seed", o->seed, "random seed");
  cmd->add_option("--type", o->type, "bcca (cluster-cluster) or bpca (particle-cluster)")->check(CLI::IsMember({"bcca", "bpca"}));
  cmd->add_option("-o,--output", o->output, "output file (.h5)")->required();
  cmd->add_flag("--force", o->force, "overwrite an existing output file");
  o->material.add_to(*cmd, /*name_positional=*/false);
  cmd->callback([o] {
    const Material mat = o->material.resolve();
    if (!o->force && std::filesystem::exists(o->output))
      throw std::runtime_error(fmt::format("{}: file exists (use --force to overwrite)", o->output));
    const auto t0 = std::chrono::steady_clock::now();
    AggregateFile file;
    file.aggregate = generate_aggregate(o->type == "bcca" ? AggregateType::Bcca : AggregateType::Bpca, o->n, o->seed, mat.r1);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    file.material = mat.in;
    file.report = structure_report(file.aggregate);
    file.program_version = kVersion;
    spdlog::info("{} aggregate of {} monomers (seed {}) built in {:.3f} s", o->type, o->n, o->seed, seconds);
    log_report(file.report, mat.r1);
    write_aggregate_file(o->output, file, o->force);
    spdlog::info("wrote {}", o->output);
  });
}

namespace {

void export_lammps_data(const std::string& input, const std::string& output, bool force) {
  const AggregateFile file = read_aggregate_file(input);
  const Aggregate& a = file.aggregate;
  // MODEL §6.5: the initial compression box, centred on the aggregate's bounding box.
  const double L = initial_box_length(a.positions, a.radius);
  const Vec3 centre = bounding_box_centre(a.positions);
  write_atomically(output, force, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << fmt::format("LAMMPS data file: dustdem {} aggregate, N = {}, seed {}, material {} (units si)\n\n", a.generator,
                       a.positions.size(), a.seed, file.material.name);
    out << fmt::format("{} atoms\n1 atom types\n\n", a.positions.size());
    for (const char* axis : {"x", "y", "z"}) out << fmt::format("{:.17g} {:.17g} {}lo {}hi\n", -L / 2, L / 2, axis, axis);
    out << "\nAtoms # sphere\n\n";
    for (std::size_t k = 0; k < a.positions.size(); ++k) {
      const Vec3 x = a.positions[k] - centre;
      out << fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", k + 1, 2 * a.radius, file.material.density, x.x, x.y, x.z);
    }
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("{}: write failed", output));
  });
  spdlog::info("wrote {} ({} atoms, box edge {:.6g} m)", output, a.positions.size(), L);
}

// A snapshot as one frame of a LAMMPS text dump (OVITO reads it; ids are 1-based).
void export_lammps_dump(const std::string& input, const std::string& output, bool force) {
  const SnapshotData s = read_snapshot(input);
  write_atomically(output, force, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS pp pp pp\n", s.step, s.n);
    for (int k = 0; k < 3; ++k) out << fmt::format("{:.17g} {:.17g}\n", -s.L / 2, s.L / 2);
    out << "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz\n";
    for (std::int64_t k = 0; k < s.n; ++k) {
      const auto* x = &s.position[3 * k];
      const auto* v = &s.velocity[3 * k];
      const auto* w = &s.angular_velocity[3 * k];
      out << fmt::format("{} 1 {:.9g} {:.17g} {:.17g} {:.17g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", s.id[k] + 1, s.r1, x[0], x[1],
                         x[2], v[0], v[1], v[2], w[0], w[1], w[2]);
    }
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("{}: write failed", output));
  });
  spdlog::info("wrote {} ({} atoms, phi = {:.4f})", output, s.n, s.phi);
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto input = std::make_shared<std::string>();
  auto data = std::make_shared<std::string>();
  auto dump = std::make_shared<std::string>();
  auto xdmf = std::make_shared<bool>(false);
  auto force = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("export", "write an aggregate (LAMMPS data) or a snapshot (LAMMPS dump) for LAMMPS/OVITO, "
                                           "or a run's run.xdmf for ParaView");
  cmd->add_option("input", *input, "aggregate file or snapshot (.h5), or a run directory with --xdmf")->required();
  auto* d = cmd->add_option("--lammps-data", *data, "LAMMPS data file of an aggregate (atom_style sphere, SI units)");
  auto* u = cmd->add_option("--lammps,--lammps-dump", *dump, "LAMMPS text dump of a snapshot (one frame)");
  auto* x = cmd->add_flag("--xdmf", *xdmf, "rebuild RUN_DIR/run.xdmf and the network files beside the snapshots (ParaView)");
  d->excludes(u);
  x->excludes(d)->excludes(u);
  cmd->add_flag("--force", *force, "overwrite an existing output file");
  cmd->callback([input, data, dump, xdmf, force] {
    if (*xdmf) {
      const RunXdmfReport r = export_run_xdmf(*input);
      spdlog::info("wrote {} ({} time steps, {} network files)", (std::filesystem::path(*input) / "run.xdmf").string(), r.steps,
                   r.network_files_written);
    } else if (!data->empty()) export_lammps_data(*input, *data, *force);
    else if (!dump->empty()) export_lammps_dump(*input, *dump, *force);
    else throw std::invalid_argument("export: give --lammps-data OUT.data (aggregate), --lammps OUT.dump (snapshot) or --xdmf (run directory)");
  });
}

}  // namespace dustdem::app
