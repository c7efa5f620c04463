#pragma once
// RUN_DIR/run.xdmf: one XDMF 3 file for the whole run, so that ParaView plays the
// compression. It holds three temporal collections, "particles", "contacts" and "box", each
// with one grid per snapshot (<Time Value> = t_tc); one collection per kind rather than one
// temporal collection of spatial ones, because ParaView renames the blocks of a spatial
// collection at every step and so loses a block selection (colour, visibility) while playing.
//   particles  Polyvertex (connectivity from the companion); radius, id, velocity,
//              angular_velocity from the snapshot; field data phi, L, t_tc, step, r1, Fc
//   contacts   Polyline cells (2 nodes each), one per contact in the snapshot's order, on the
//              points of the snapshot's network companion (network_file.hpp); cell attributes
//              F_jkr, F_damp, x, d, phi_twist from the snapshot, xi_norm = |ξ| and
//              zeta_norm = |ζ| from the companion; an empty grid for a step without contacts
//   box        the outline of [−L/2, L/2]³: 8 points, 12 line cells, inline
// Paths inside are relative to RUN_DIR, so a run directory can be moved or copied as a whole.
// The per-snapshot .xdmf files (particles only) are still written beside each snapshot.
#include <cstdint>
#include <string>
#include <vector>

namespace dustdem {

// One time step as written into run.xdmf.
struct XdmfStep {
  std::string name;          // phi_0.010
  std::string snapshot;      // snapshots/phi_0.010.h5, relative to the run directory
  std::string network;       // snapshots/network/phi_0.010.network.h5
  double t_tc = 0, L = 0, phi = 0, r1 = 0, Fc = 0;
  std::int64_t step = 0, n_particles = 0, n_contacts = 0, n_points = 0;  // n_points: network grid
};

// The XML text of run.xdmf for these steps, in the order given. Pure.
std::string run_xdmf_text(const std::vector<XdmfStep>& steps);

struct RunXdmfReport {
  std::size_t steps = 0, network_files_written = 0;
};

// `dustdem export RUN_DIR --xdmf`: reads every snapshots/phi_*.h5, then (only when all of them
// could be read) writes every companion and run.xdmf, each atomically. Throws
// std::runtime_error naming the first file that cannot be read; nothing is written then.
RunXdmfReport export_run_xdmf(const std::string& run_dir);

// The compression's hook, called after each snapshot: makes the companions that are missing
// or do not match their snapshot (the new one, those of a run written before run.xdmf
// existed) and rewrites run.xdmf atomically. Never throws: a snapshot that cannot be read is
// left out of run.xdmf with a warning, and any other failure is logged as a warning, because
// a visualisation file must not stop a compression.
void update_run_xdmf(const std::string& run_dir) noexcept;

}  // namespace dustdem
