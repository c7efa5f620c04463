#include "io/snapshot_file.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "io/atomic_write.hpp"
#include "io/h5.hpp"

namespace dustdem {

void write_snapshot(const std::string& path, const SnapshotData& s) {
  const auto n = static_cast<std::size_t>(s.n);
  const std::vector<double> radius(n, s.r1);
  write_atomically(path, /*overwrite=*/true, [&](const std::string& tmp) {
    const auto f = h5::File::create(tmp);
    f.create_group("particles");
    f.write("particles/id", s.id, 1);
    f.write("particles/position", s.position, 3);
    f.write("particles/velocity", s.velocity, 3);
    f.write("particles/angular_velocity", s.angular_velocity, 3);
    f.write("particles/radius", radius, 1);
    f.create_group("contacts");
    f.write("contacts/ids", s.contact_ids, 2);
    f.write("contacts/x", s.x, 1);
    f.write("contacts/F_jkr", s.F_jkr, 1);
    f.write("contacts/F_damp", s.F_damp, 1);
    f.write("contacts/d", s.d, 1);
    f.write("contacts/phi_twist", s.phi_twist, 1);
    f.write("contacts/xi", s.xi, 3);
    f.write("contacts/zeta", s.zeta, 3);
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
    if (!out) throw std::runtime_error(xdmf + ": write failed");
  });
}

SnapshotData read_snapshot(const std::string& path) {
  const auto f = h5::File::open_read(path);
  if (!f.has_attribute("format") || f.get_string("format") != "dustdem-snapshot")
    throw std::runtime_error(fmt::format("{}: not a dustdem snapshot", path));
  if (f.get_int("schema_version") != kSnapshotSchemaVersion)
    throw std::runtime_error(fmt::format("{}: snapshot schema_version {} is not supported", path, f.get_int("schema_version")));
  SnapshotData s;
  s.t_tc = f.get_double("t_tc"); s.L = f.get_double("L"); s.phi = f.get_double("phi"); s.r1 = f.get_double("r1");
  s.Fc = f.get_double("Fc"); s.c0 = f.get_double("c0"); s.n = f.get_int("n"); s.step = f.get_int("step");
  s.position = f.read_doubles("particles/position", 3);
  s.velocity = f.read_doubles("particles/velocity", 3);
  s.angular_velocity = f.read_doubles("particles/angular_velocity", 3);
  s.id = f.read_int64s("particles/id", 1);
  s.contact_ids = f.read_int64s("contacts/ids", 2);
  s.x = f.read_doubles("contacts/x", 1);
  s.F_jkr = f.read_doubles("contacts/F_jkr", 1);
  s.F_damp = f.read_doubles("contacts/F_damp", 1);
  s.d = f.read_doubles("contacts/d", 1);
  if (s.position.size() != static_cast<std::size_t>(3 * s.n) || s.velocity.size() != s.position.size() ||
      s.angular_velocity.size() != s.position.size() || s.id.size() != static_cast<std::size_t>(s.n) ||
      s.x.size() * 2 != s.contact_ids.size())
    throw std::runtime_error(fmt::format("{}: inconsistent snapshot sizes", path));
  return s;
}

}  // namespace dustdem
