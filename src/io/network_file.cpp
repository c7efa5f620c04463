#include "io/network_file.hpp"

#include <cmath>
#include <filesystem>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "io/atomic_write.hpp"
#include "io/h5.hpp"
#include "space/periodic_box.hpp"

namespace dustdem {

NetworkGeometry network_geometry(const SnapshotData& s, const std::vector<double>& xi, const std::vector<double>& zeta) {
  const std::size_t n = s.id.size(), nc = s.contact_ids.size() / 2;
  if (s.position.size() != 3 * n || xi.size() != 3 * nc || zeta.size() != 3 * nc)
    throw std::runtime_error(fmt::format("inconsistent sizes: {} particles, {} positions, {} contacts, {} xi, {} zeta", n,
                                         s.position.size() / 3, nc, xi.size() / 3, zeta.size() / 3));
  if (!(s.L > 0)) throw std::runtime_error(fmt::format("box edge L = {} is not positive", s.L));
  // Contacts name particles by id; the particles are stored in the engine's (sorted) order.
  std::unordered_map<std::int64_t, std::int64_t> row;
  for (std::size_t k = 0; k < n; ++k)
    if (!row.emplace(s.id[k], static_cast<std::int64_t>(k)).second)
      throw std::runtime_error(fmt::format("particle id {} appears twice", s.id[k]));
  auto row_of = [&](std::size_t c, int end) {
    const auto it = row.find(s.contact_ids[2 * c + end]);
    if (it == row.end()) throw std::runtime_error(fmt::format("contact {} names particle id {}, which is not in /particles/id", c, s.contact_ids[2 * c + end]));
    return it->second;
  };

  NetworkGeometry g;
  g.n_particles = static_cast<std::int64_t>(n);
  g.points = s.position;
  g.lines.reserve(2 * nc);
  const double inv_L = 1.0 / s.L;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::int64_t a = row_of(c, 0), b = row_of(c, 1);
    // Endpoint x_a − r_ab = x_b + s L with s the engine's minimum-image shift of x_a − x_b.
    double end[3];
    bool across = false;
    for (int k = 0; k < 3; ++k) {
      const double xb = s.position[3 * b + k];
      const double shift = image_shift(s.position[3 * a + k] - xb, inv_L);
      across = across || shift != 0;
      end[k] = xb + shift * s.L;
    }
    std::int64_t to = b;
    if (across) {
      to = g.n_particles + g.n_images++;
      g.points.insert(g.points.end(), end, end + 3);
      g.image_of.push_back(b);
    }
    g.lines.insert(g.lines.end(), {a, to});
    g.xi_norm.push_back(std::hypot(xi[3 * c], xi[3 * c + 1], xi[3 * c + 2]));
    g.zeta_norm.push_back(std::hypot(zeta[3 * c], zeta[3 * c + 1], zeta[3 * c + 2]));
  }
  return g;
}

SnapshotNetwork read_snapshot_network(const std::string& snapshot_path) {
  SnapshotNetwork out;
  out.snapshot = read_snapshot(snapshot_path);
  const auto f = h5::File::open_read(snapshot_path);
  const auto xi = f.read_doubles("contacts/xi", 3);
  const auto zeta = f.read_doubles("contacts/zeta", 3);
  try {
    out.geometry = network_geometry(out.snapshot, xi, zeta);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("{}: {}", snapshot_path, e.what()));
  }
  return out;
}

std::string network_file_path(const std::string& snapshot_path) {
  const std::filesystem::path p(snapshot_path);
  return (p.parent_path() / "network" / (p.stem().string() + ".network.h5")).string();
}

void write_network_file(const std::string& path, const std::string& snapshot_path, const SnapshotData& s, const NetworkGeometry& g) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  write_atomically(path, /*overwrite=*/true, [&](const std::string& tmp) {
    const auto f = h5::File::create(tmp);
    std::vector<std::int64_t> vertices(static_cast<std::size_t>(g.n_particles));
    std::iota(vertices.begin(), vertices.end(), std::int64_t{0});
    f.write("vertices", vertices, 1);
    f.write("points", g.points, 3);
    f.write("lines", g.lines, 2);
    f.write("image_of", g.image_of, 1);
    f.write("xi_norm", g.xi_norm, 1);
    f.write("zeta_norm", g.zeta_norm, 1);
    f.set("format", std::string("dustdem-network"));
    f.set("schema_version", kNetworkSchemaVersion);
    f.set("snapshot", std::filesystem::path(snapshot_path).filename().string());
    f.set("snapshot_step", s.step);
    f.set("snapshot_t_tc", s.t_tc);
    f.set("n_particles", g.n_particles);
    f.set("n_contacts", g.n_contacts());
    f.set("n_images", g.n_images);
    f.flush();
  });
}

std::optional<NetworkFileInfo> read_network_file_info(const std::string& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  try {
    const auto f = h5::File::open_read(path);
    if (f.get_string("format") != "dustdem-network" || f.get_int("schema_version") != kNetworkSchemaVersion) return std::nullopt;
    NetworkFileInfo i;
    i.snapshot_step = f.get_int("snapshot_step");
    i.snapshot_t_tc = f.get_double("snapshot_t_tc");
    i.n_particles = f.get_int("n_particles");
    i.n_contacts = f.get_int("n_contacts");
    i.n_images = f.get_int("n_images");
    return i;
  } catch (const std::runtime_error&) {
    return std::nullopt;
  }
}

}  // namespace dustdem
