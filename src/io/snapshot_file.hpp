#pragma once
// Snapshots (HDF5), schema "dustdem-snapshot" version 2, with an XDMF file beside each so
// ParaView opens the particles with their radius:
//   /particles/{id [N], position, velocity, angular_velocity [N,3], radius [N]}
//   /contacts/{ids [Nc,2], x, F_jkr, F_damp, d, phi_twist [Nc], xi, zeta [Nc,3]}
//   root attributes: format, schema_version, step, t, t_tc, L, phi, n, n_contacts, r1, Fc,
//   delta0, c0, E_kin_box, E_kin_peculiar, material_name, program_version, and (version 2)
//   checksum: FNV-1a over every dataset (in the order of kSets in snapshot_file.cpp) and the
//   numeric attributes t, t_tc, L, phi, r1, Fc, delta0, c0, E_kin_box, E_kin_peculiar, step, n;
//   and a checksum attribute on each dataset of kSets (FNV-1a of its bytes), which names it.
// Version 1 files (no checksum) are still read, with a warning: users have such files.
#include <string>
#include <vector>

#include <cstdint>

namespace dustdem {

// 2: a checksum attribute over every dataset and the numeric attributes.
inline constexpr std::int64_t kSnapshotSchemaVersion = 2;

// A snapshot's content as plain data (the engine fills it, analysis reads it back).
struct SnapshotData {
  double t = 0, t_tc = 0, L = 0, phi = 0, r1 = 0, Fc = 0, delta0 = 0, c0 = 0;
  double E_kin_box = 0, E_kin_peculiar = 0;  // both kinetic energies (MODEL §7)
  std::int64_t n = 0, step = 0;
  std::string material_name, program_version;
  std::vector<double> position, velocity, angular_velocity;  // [N,3] flat
  std::vector<std::int64_t> id;
  std::vector<std::int64_t> contact_ids;  // [Nc,2] flat
  std::vector<double> x, F_jkr, F_damp, d, phi_twist;
  std::vector<double> xi, zeta;  // [Nc,3] flat: rolling and sliding displacements [m]
};

void write_snapshot(const std::string& path, const SnapshotData& s);
// The XDMF companion of an HDF5 snapshot (path ends in .h5 → .xdmf).
void write_snapshot_xdmf(const std::string& h5_path, std::size_t n);

// Reads every dataset, verifies the checksum (version 2) and every shape, id and value that
// analysis relies on; throws std::runtime_error naming the file, dataset, row and value.
SnapshotData read_snapshot(const std::string& path);

}  // namespace dustdem
