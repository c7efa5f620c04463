#include "io/xdmf_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "io/atomic_write.hpp"
#include "io/h5.hpp"
#include "io/network_file.hpp"
#include "io/snapshot_file.hpp"

namespace dustdem {

namespace fs = std::filesystem;

namespace {

// ---- the XML ----

std::string hdf_item(const std::string& file, const std::string& dataset, std::int64_t rows, int cols, bool is_int) {
  const std::string dims = cols == 1 ? fmt::format("{}", rows) : fmt::format("{} {}", rows, cols);
  return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"8\" Format=\"HDF\">{}:/{}</DataItem>", dims,
                     is_int ? "Int" : "Float", file, dataset);
}

void attribute(std::string& out, const std::string& name, const char* center, const std::string& item, bool vector = false) {
  out += fmt::format("      <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n        {}\n      </Attribute>\n", name,
                     vector ? "Vector" : "Scalar", center, item);
}

// Per-step numbers ParaView shows as field data of the particles block.
void field(std::string& out, const std::string& name, double v) {
  attribute(out, name, "Grid", fmt::format("<DataItem Dimensions=\"1\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">{}</DataItem>", v));
}

// Every grid carries its own time: the three kinds are three temporal collections.
void open_grid(std::string& out, const XdmfStep& s) {
  out += fmt::format("    <Grid Name=\"{}\" GridType=\"Uniform\">\n      <Time Value=\"{}\"/>\n", s.name, s.t_tc);
}

void particles_grid(std::string& out, const XdmfStep& s) {
  const std::int64_t n = s.n_particles;
  open_grid(out, s);
  // Explicit connectivity: without it the Xdmf3 readers make no cells and ParaView draws nothing.
  out += fmt::format("      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\">\n        {}\n      </Topology>\n", n,
                     hdf_item(s.network, "vertices", n, 1, true));
  out += fmt::format("      <Geometry GeometryType=\"XYZ\">\n        {}\n      </Geometry>\n", hdf_item(s.snapshot, "particles/position", n, 3, false));
  attribute(out, "radius", "Node", hdf_item(s.snapshot, "particles/radius", n, 1, false));
  attribute(out, "id", "Node", hdf_item(s.snapshot, "particles/id", n, 1, true));
  attribute(out, "velocity", "Node", hdf_item(s.snapshot, "particles/velocity", n, 3, false), true);
  attribute(out, "angular_velocity", "Node", hdf_item(s.snapshot, "particles/angular_velocity", n, 3, false), true);
  field(out, "phi", s.phi);
  field(out, "L", s.L);
  field(out, "t_tc", s.t_tc);
  field(out, "step", static_cast<double>(s.step));
  field(out, "r1", s.r1);  // so that a ParaView script can scale tubes and forces (F / Fc)
  field(out, "Fc", s.Fc);
  out += "    </Grid>\n";
}

void contacts_grid(std::string& out, const XdmfStep& s) {
  const std::int64_t nc = s.n_contacts;
  open_grid(out, s);
  if (nc == 0) {
    // An empty HDF5 dataset is no valid XDMF item, and a missing step would show the previous
    // step's network: an empty topology, which every ParaView XDMF reader takes.
    out += "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"0\" NodesPerElement=\"1\"/>\n";
    out += fmt::format("      <Geometry GeometryType=\"XYZ\">\n        {}\n      </Geometry>\n    </Grid>\n", hdf_item(s.network, "points", s.n_points, 3, false));
    return;
  }
  out += fmt::format("      <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"{}\">\n        {}\n      </Topology>\n",
                     nc, hdf_item(s.network, "lines", nc, 2, true));
  out += fmt::format("      <Geometry GeometryType=\"XYZ\">\n        {}\n      </Geometry>\n", hdf_item(s.network, "points", s.n_points, 3, false));
  for (const char* name : {"F_jkr", "F_damp", "x", "d", "phi_twist"})
    attribute(out, name, "Cell", hdf_item(s.snapshot, std::string("contacts/") + name, nc, 1, false));
  for (const char* name : {"xi_norm", "zeta_norm"}) attribute(out, name, "Cell", hdf_item(s.network, name, nc, 1, false));
  out += "    </Grid>\n";
}

// Corner k has coordinate +L/2 along axis a where bit a of k is set; an edge joins two corners
// that differ in one bit.
void box_grid(std::string& out, const XdmfStep& s) {
  std::string corners, edges;
  for (int k = 0; k < 8; ++k)
    corners += fmt::format(" {} {} {}", (k & 1 ? 0.5 : -0.5) * s.L, (k & 2 ? 0.5 : -0.5) * s.L, (k & 4 ? 0.5 : -0.5) * s.L);
  for (int k = 0; k < 8; ++k)
    for (int bit = 1; bit < 8; bit <<= 1)
      if (!(k & bit)) edges += fmt::format(" {} {}", k, k | bit);
  open_grid(out, s);
  out += fmt::format("      <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"12\">\n"
                     "        <DataItem Dimensions=\"12 2\" NumberType=\"Int\" Format=\"XML\">{}</DataItem>\n      </Topology>\n", edges);
  out += fmt::format("      <Geometry GeometryType=\"XYZ\">\n        <DataItem Dimensions=\"8 3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">{}</DataItem>\n"
                     "      </Geometry>\n", corners);
  out += "    </Grid>\n";
}

// ---- the run directory ----

// File names go into XML and into XDMF's "file:/dataset" references unescaped.
bool plain_name(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-'; });
}

std::vector<fs::path> list_snapshots(const fs::path& run_dir) {
  std::vector<fs::path> out;
  const fs::path dir = run_dir / "snapshots";
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name.rfind("phi_", 0) != 0 || e.path().extension() != ".h5") continue;
    if (!plain_name(name)) {
      spdlog::warn("{}: left out of run.xdmf (only letters, digits, '.', '_', '-' in snapshot names)", e.path().string());
      continue;
    }
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

XdmfStep step_entry(const fs::path& snapshot, const SnapshotData& s, std::int64_t n_contacts, std::int64_t n_points) {
  XdmfStep e;
  e.name = snapshot.stem().string();
  e.snapshot = (fs::path("snapshots") / snapshot.filename()).string();
  e.network = network_file_path(e.snapshot);
  e.t_tc = s.t_tc; e.L = s.L; e.phi = s.phi; e.r1 = s.r1; e.Fc = s.Fc; e.step = s.step; e.n_particles = s.n;
  e.n_contacts = n_contacts;
  e.n_points = n_points;
  return e;
}

// The root attributes only (a full read is needed only when the companion must be made).
SnapshotData read_snapshot_header(const std::string& path, std::int64_t* n_contacts) {
  const auto f = h5::File::open_read(path);
  if (!f.has_attribute("format") || f.get_string("format") != "dustdem-snapshot")
    throw std::runtime_error(fmt::format("{}: not a dustdem snapshot", path));
  if (const auto v = f.get_int("schema_version"); v != 1 && v != kSnapshotSchemaVersion)
    throw std::runtime_error(fmt::format("{}: snapshot schema_version {} is not supported", path, f.get_int("schema_version")));
  SnapshotData s;
  s.t_tc = f.get_double("t_tc"); s.L = f.get_double("L"); s.phi = f.get_double("phi");
  s.r1 = f.get_double("r1"); s.Fc = f.get_double("Fc");
  s.n = f.get_int("n"); s.step = f.get_int("step");
  *n_contacts = f.get_int("n_contacts");
  return s;
}

void write_run_xdmf(const fs::path& run_dir, std::vector<XdmfStep> steps) {
  std::stable_sort(steps.begin(), steps.end(), [](const XdmfStep& a, const XdmfStep& b) { return a.t_tc < b.t_tc; });
  const std::string path = (run_dir / "run.xdmf").string();
  const std::string text = run_xdmf_text(steps);
  write_atomically(path, /*overwrite=*/true, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("{}: write failed", path));
  });
}

}  // namespace

std::string run_xdmf_text(const std::vector<XdmfStep>& steps) {
  // Three temporal collections (particles, contacts, box) rather than one of spatial
  // collections: ParaView's XDMF readers rename the blocks of a spatial collection at every
  // step ("contacts", "contacts[1]", ...), so a block chosen in one step is lost in the next;
  // with one collection per kind the block names stay "particles", "contacts", "box".
  std::string out = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  const std::pair<const char*, void (*)(std::string&, const XdmfStep&)> kinds[] = {
      {"particles", particles_grid}, {"contacts", contacts_grid}, {"box", box_grid}};
  for (const auto& [kind, grid] : kinds) {
    out += fmt::format("  <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", kind);
    for (const auto& s : steps) grid(out, s);
    out += "  </Grid>\n";
  }
  out += " </Domain>\n</Xdmf>\n";
  return out;
}

RunXdmfReport export_run_xdmf(const std::string& run_dir) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(fmt::format("{}: not a directory (export --xdmf takes a run directory)", run_dir));
  const auto snapshots = list_snapshots(dir);
  if (snapshots.empty()) throw std::runtime_error(fmt::format("{}: no snapshots (snapshots/phi_*.h5)", run_dir));
  // Read everything first, so that an unreadable snapshot leaves the files on disk as they were.
  std::vector<SnapshotNetwork> networks;
  for (const auto& p : snapshots) networks.push_back(read_snapshot_network(p.string()));
  std::vector<XdmfStep> steps;
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const auto& [s, g] = networks[k];
    write_network_file(network_file_path(snapshots[k].string()), snapshots[k].string(), s, g);
    steps.push_back(step_entry(snapshots[k], s, g.n_contacts(), g.n_particles + g.n_images));
  }
  write_run_xdmf(dir, steps);
  return {steps.size(), snapshots.size()};
}

void update_run_xdmf(const std::string& run_dir) noexcept {
  try {
    std::vector<XdmfStep> steps;
    std::size_t made = 0;
    for (const auto& p : list_snapshots(fs::path(run_dir))) {
      try {
        std::int64_t n_contacts = 0;
        const SnapshotData head = read_snapshot_header(p.string(), &n_contacts);
        const std::string companion = network_file_path(p.string());
        const auto info = read_network_file_info(companion);
        if (info && info->snapshot_step == head.step && info->snapshot_t_tc == head.t_tc && info->n_particles == head.n &&
            info->n_contacts == n_contacts) {
          steps.push_back(step_entry(p, head, n_contacts, info->n_particles + info->n_images));
          continue;
        }
        const SnapshotNetwork net = read_snapshot_network(p.string());
        write_network_file(companion, p.string(), net.snapshot, net.geometry);
        ++made;
        steps.push_back(step_entry(p, net.snapshot, net.geometry.n_contacts(), net.geometry.n_particles + net.geometry.n_images));
      } catch (const std::exception& e) {
        spdlog::warn("run.xdmf: snapshot left out: {}", e.what());
      }
    }
    if (steps.empty()) return;
    write_run_xdmf(fs::path(run_dir), steps);
    spdlog::debug("{}: {} steps ({} network files made)", (fs::path(run_dir) / "run.xdmf").string(), steps.size(), made);
  } catch (const std::exception& e) {
    spdlog::warn("{}: not updated: {}", (fs::path(run_dir) / "run.xdmf").string(), e.what());
  }
}

}  // namespace dustdem
