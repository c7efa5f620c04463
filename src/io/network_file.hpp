#pragma once
// The contact network of a snapshot as drawable geometry, in a companion HDF5 file beside it
// (schema "dustdem-network" version 1). It is derived data for ParaView only: the snapshot
// schema stays as analysis reads it, and `dustdem export RUN_DIR --xdmf` rebuilds every
// companion from the snapshots.
//   /points [N+M,3]   the particle centres in the snapshot's row order, then M image points
//   /lines [Nc,2]     int64 point indices of each contact, in the snapshot's contact order
//   /vertices [N]     int64 0 … N−1, the particles' vertex cells (the Xdmf3 readers make no
//                     cells for a Polyvertex topology without connectivity)
//   /image_of [M]     int64 snapshot row of the particle each image point is an image of
//   /xi_norm, /zeta_norm [Nc]   |ξ|, |ζ| [m]
//   root attributes: format, schema_version, snapshot (file name), snapshot_step,
//   snapshot_t_tc, n_particles, n_contacts, n_images.
// A contact across a periodic face is drawn from x_a to the image x_a − r_ab of its partner
// (r_ab the minimum-image vector, the engine's own rule), so the line has the contact's
// true length and direction; a contact inside the box ends on the partner's centre.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/snapshot_file.hpp"

namespace dustdem {

inline constexpr std::int64_t kNetworkSchemaVersion = 1;

struct NetworkGeometry {
  std::int64_t n_particles = 0, n_images = 0;
  std::vector<double> points;        // [(N+M),3] flat
  std::vector<std::int64_t> lines;   // [Nc,2] flat
  std::vector<std::int64_t> image_of;
  std::vector<double> xi_norm, zeta_norm;
  std::int64_t n_contacts() const { return static_cast<std::int64_t>(lines.size() / 2); }
};

// Pure: xi and zeta are the snapshot's [Nc,3] datasets (flat). Throws std::runtime_error on a
// contact naming an unknown particle id or on inconsistent sizes.
NetworkGeometry network_geometry(const SnapshotData& s, const std::vector<double>& xi, const std::vector<double>& zeta);

// Reads a snapshot (and the datasets read_snapshot leaves out) and builds its network.
// Errors name the file.
struct SnapshotNetwork {
  SnapshotData snapshot;
  NetworkGeometry geometry;
};
SnapshotNetwork read_snapshot_network(const std::string& snapshot_path);

// RUN_DIR/snapshots/phi_0.010.h5 → RUN_DIR/snapshots/network/phi_0.010.network.h5. A folder
// of its own, so that code listing snapshots/phi_*.h5 (dustdem analyze, users' scripts) never
// takes a companion for a snapshot.
std::string network_file_path(const std::string& snapshot_path);

// Atomic (write_atomically): a reader sees the old companion or the new one.
void write_network_file(const std::string& path, const std::string& snapshot_path, const SnapshotData& s, const NetworkGeometry& g);

// What a companion says about the snapshot it was made from; nullopt when it is missing or
// unreadable (then it is simply made again).
struct NetworkFileInfo {
  std::int64_t snapshot_step = 0, n_particles = 0, n_contacts = 0, n_images = 0;
  double snapshot_t_tc = 0;
};
std::optional<NetworkFileInfo> read_network_file_info(const std::string& path);

}  // namespace dustdem
