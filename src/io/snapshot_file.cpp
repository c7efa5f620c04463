#include "io/snapshot_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "io/atomic_write.hpp"
#include "io/fnv1a.hpp"
#include "io/h5.hpp"

namespace dustdem {

namespace {

// The root attributes that statistics depend on, in checksum order.
constexpr const char* kSummedDoubles[] = {"t", "t_tc", "L", "phi", "r1", "Fc", "delta0", "c0", "E_kin_box", "E_kin_peculiar"};
constexpr const char* kSummedInts[] = {"step", "n"};

template <class S>  // SnapshotData or const SnapshotData
auto& member(S& s, std::string_view name) {
  if (name == "t") return s.t;
  if (name == "t_tc") return s.t_tc;
  if (name == "L") return s.L;
  if (name == "phi") return s.phi;
  if (name == "r1") return s.r1;
  if (name == "Fc") return s.Fc;
  if (name == "delta0") return s.delta0;
  if (name == "c0") return s.c0;
  if (name == "E_kin_box") return s.E_kin_box;
  return s.E_kin_peculiar;
}
template <class S>
auto& int_member(S& s, std::string_view name) { return name == "step" ? s.step : s.n; }

// Datasets in checksum order: name, columns, member (exactly one of the two is set).
struct SnapshotSet {
  const char* name;
  std::size_t cols;
  std::vector<double> SnapshotData::*reals;
  std::vector<std::int64_t> SnapshotData::*ints;
  bool finite;  // NaN or inf here is corruption (phi_twist, xi, zeta are not used by analysis)
};
constexpr SnapshotSet kSets[] = {
    {"particles/id", 1, nullptr, &SnapshotData::id, false},
    {"particles/position", 3, &SnapshotData::position, nullptr, true},
    {"particles/velocity", 3, &SnapshotData::velocity, nullptr, true},
    {"particles/angular_velocity", 3, &SnapshotData::angular_velocity, nullptr, true},
    {"contacts/ids", 2, nullptr, &SnapshotData::contact_ids, false},
    {"contacts/x", 1, &SnapshotData::x, nullptr, true},
    {"contacts/F_jkr", 1, &SnapshotData::F_jkr, nullptr, true},
    {"contacts/F_damp", 1, &SnapshotData::F_damp, nullptr, true},
    {"contacts/d", 1, &SnapshotData::d, nullptr, true},
    {"contacts/phi_twist", 1, &SnapshotData::phi_twist, nullptr, false},
    {"contacts/xi", 3, &SnapshotData::xi, nullptr, false},
    {"contacts/zeta", 3, &SnapshotData::zeta, nullptr, false},
};

std::int64_t checksum_of(const SnapshotData& s, const std::vector<double>& radius) {
  Fnv1a sum;
  for (const auto& d : kSets) {
    if (d.reals) sum.add(s.*d.reals);
    else sum.add(s.*d.ints);
  }
  sum.add(radius);
  for (const char* a : kSummedDoubles) sum.add(&member(s, a), sizeof(double));
  for (const char* a : kSummedInts) sum.add(&int_member(s, a), sizeof(std::int64_t));
  return sum.value();
}

}  // namespace

void write_snapshot(const std::string& path, const SnapshotData& s) {
  const auto n = static_cast<std::size_t>(s.n);
  const std::vector<double> radius(n, s.r1);
  write_atomically(path, /*overwrite=*/true, [&](const std::string& tmp) {
    const auto f = h5::File::create(tmp);
    f.create_group("particles");
    f.create_group("contacts");
    for (const auto& d : kSets) {  // each dataset also carries its own checksum, so a flipped bit names its dataset
      Fnv1a own;
      if (d.reals) { f.write(d.name, s.*d.reals, d.cols); own.add(s.*d.reals); }
      else { f.write(d.name, s.*d.ints, d.cols); own.add(s.*d.ints); }
      f.set("checksum", own.value(), d.name);
    }
    f.write("particles/radius", radius, 1);
    f.set("format", std::string("dustdem-snapshot"));
    f.set("schema_version", kSnapshotSchemaVersion);
    f.set("step", s.step);
    f.set("t", s.t);
    f.set("t_tc", s.t_tc);
    f.set("L", s.L);
    f.set("phi", s.phi);
    f.set("n", s.n);
    f.set("n_contacts", static_cast<std::int64_t>(s.x.size()));
    f.set("r1", s.r1);
    f.set("Fc", s.Fc);
    f.set("delta0", s.delta0);
    f.set("c0", s.c0);
    f.set("E_kin_box", s.E_kin_box);
    f.set("E_kin_peculiar", s.E_kin_peculiar);
    f.set("material_name", s.material_name);
    f.set("program_version", s.program_version);
    f.set("checksum", checksum_of(s, radius));
    f.flush();
  });
  write_snapshot_xdmf(path, n);
}

void write_snapshot_xdmf(const std::string& h5_path, std::size_t n) {
  const std::filesystem::path h5(h5_path);
  const std::string xdmf = (h5.parent_path() / h5.stem()).string() + ".xdmf";
  const std::string file = h5.filename().string();
  write_atomically(xdmf, true, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"particles\" GridType=\"Uniform\">\n";
    out << fmt::format("   <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\"/>\n", n);
    out << "   <Geometry GeometryType=\"XYZ\">\n";
    out << fmt::format("    <DataItem Dimensions=\"{} 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/particles/position</DataItem>\n", n, file);
    out << "   </Geometry>\n";
    for (const char* name : {"radius", "id"}) {
      out << fmt::format("   <Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Node\">\n", name);
      out << fmt::format("    <DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"8\" Format=\"HDF\">{}:/particles/{}</DataItem>\n", n,
                         std::string(name) == "id" ? "Int" : "Float", file, name);
      out << "   </Attribute>\n";
    }
    for (const char* name : {"velocity", "angular_velocity"}) {
      out << fmt::format("   <Attribute Name=\"{}\" AttributeType=\"Vector\" Center=\"Node\">\n", name);
      out << fmt::format("    <DataItem Dimensions=\"{} 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/particles/{}</DataItem>\n", n, file, name);
      out << "   </Attribute>\n";
    }
    out << "  </Grid>\n </Domain>\n</Xdmf>\n";
    out.flush();  // a full disk shows here, not only at the (unchecked) close
    if (!out) throw std::runtime_error(fmt::format("{}: write failed: {}", xdmf, std::strerror(errno ? errno : EIO)));
    out.close();
    if (out.fail()) throw std::runtime_error(fmt::format("{}: write failed: {}", xdmf, std::strerror(errno ? errno : EIO)));
  });
}

namespace {

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw std::runtime_error(fmt::format("{}: {}", path, what));
}

std::size_t expect_rows(const std::string& path, const char* name, std::size_t got, std::size_t want, const char* why) {
  if (got != want) bad(path, fmt::format("dataset '{}' has {} rows, expected {} ({})", name, got, want, why));
  return got;
}

void check_positive(const std::string& path, const char* attr, double v) {
  if (!(std::isfinite(v) && v > 0)) bad(path, fmt::format("attribute '{}' = {} is not a positive number", attr, v));
}

// Every shape, id and value analysis relies on, so that a damaged file is one clear line
// rather than wrong statistics or an out-of-range access.
void validate(const std::string& path, const SnapshotData& s) {
  if (s.n < 0) bad(path, fmt::format("attribute 'n' = {} is negative", s.n));
  for (const char* a : {"L", "r1", "Fc"}) check_positive(path, a, member(s, a));
  for (const char* a : {"t", "t_tc", "phi", "c0", "delta0", "E_kin_box", "E_kin_peculiar"})
    if (!std::isfinite(member(s, a)))
      bad(path, fmt::format("attribute '{}' = {} is not finite", a, member(s, a)));
  const auto n = static_cast<std::size_t>(s.n);
  const std::size_t nc = s.contact_ids.size() / 2;
  for (const auto& d : kSets) {
    const bool particle = std::string_view(d.name).rfind("particles/", 0) == 0;
    const std::size_t size = d.reals ? (s.*d.reals).size() : (s.*d.ints).size();
    expect_rows(path, d.name, size / d.cols, particle ? n : nc, particle ? "attribute n" : "rows of contacts/ids");
    if (d.reals && d.finite)
      for (std::size_t k = 0; k < size; ++k)
        if (!std::isfinite((s.*d.reals)[k])) bad(path, fmt::format("dataset '{}' row {}: {} is not finite", d.name, k / d.cols, (s.*d.reals)[k]));
  }
  std::vector<char> seen(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t id = s.id[k];
    if (id < 0 || static_cast<std::size_t>(id) >= n || seen[static_cast<std::size_t>(id)])
      bad(path, fmt::format("dataset 'particles/id' row {}: id {} is out of range [0, {}) or repeated", k, id, n));
    seen[static_cast<std::size_t>(id)] = 1;
  }
  for (std::size_t k = 0; k < nc; ++k) {
    const std::int64_t a = s.contact_ids[2 * k], b = s.contact_ids[2 * k + 1];
    if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= n || static_cast<std::size_t>(b) >= n)
      bad(path, fmt::format("dataset 'contacts/ids' row {} = ({}, {}) names no particle (ids are 0..{})", k, a, b, s.n - 1));
    if (a == b) bad(path, fmt::format("dataset 'contacts/ids' row {} = ({}, {}) is a particle in contact with itself", k, a, b));
  }
}

}  // namespace

SnapshotData read_snapshot(const std::string& path) {
  const auto f = h5::File::open_read(path);
  if (!f.has_attribute("format") || f.get_string("format") != "dustdem-snapshot")
    bad(path, "not a dustdem snapshot (attribute 'format' missing or different)");
  const std::int64_t version = f.get_int("schema_version");
  if (version != kSnapshotSchemaVersion && version != 1)
    bad(path, fmt::format("snapshot schema_version {} is not supported (this dustdem reads 1 and {})", version, kSnapshotSchemaVersion));
  SnapshotData s;
  for (const char* a : kSummedDoubles) member(s, a) = f.get_double(a);
  for (const char* a : kSummedInts) int_member(s, a) = f.get_int(a);
  for (const auto& d : kSets) {
    if (d.reals) s.*d.reals = f.read_doubles(d.name, d.cols);
    else s.*d.ints = f.read_int64s(d.name, d.cols);
  }
  const auto radius = f.read_doubles("particles/radius", 1);
  if (f.has_attribute("material_name")) s.material_name = f.get_string("material_name");
  if (f.has_attribute("program_version")) s.program_version = f.get_string("program_version");
  // Shapes and ranges first (they name the dataset, row and value), then the checksums.
  validate(path, s);
  expect_rows(path, "particles/radius", radius.size(), static_cast<std::size_t>(s.n), "attribute n");
  if (version == 1) {
    spdlog::warn("{}: snapshot schema 1 has no checksum: its values are checked for shape and range only", path);
    return s;
  }
  for (const auto& d : kSets) {
    Fnv1a own;
    if (d.reals) own.add(s.*d.reals);
    else own.add(s.*d.ints);
    if (f.get_int("checksum", d.name) != own.value())
      bad(path, fmt::format("dataset '{}': checksum mismatch (corrupt snapshot: a value changed after it was written)", d.name));
  }
  if (f.get_int("checksum") != checksum_of(s, radius))
    bad(path, "checksum mismatch over the attributes and particles/radius (corrupt snapshot)");
  return s;
}

}  // namespace dustdem
