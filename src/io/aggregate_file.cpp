#include "io/aggregate_file.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "io/atomic_write.hpp"
#include "io/h5.hpp"

namespace dustdem {

void write_aggregate_file(const std::string& path, const AggregateFile& file, bool overwrite) {
  write_atomically(path, overwrite, [&](const std::string& tmp) {
    const auto f = h5::File::create(tmp);
    const Aggregate& a = file.aggregate;
    std::vector<double> pos;
    pos.reserve(3 * a.positions.size());
    for (const auto& p : a.positions) pos.insert(pos.end(), {p.x, p.y, p.z});
    f.write("positions", pos, 3);
    std::vector<std::int64_t> bonds;
    for (const auto& b : a.bonds) bonds.insert(bonds.end(), {b.i, b.j});
    f.write("bonds", bonds, 2);
    f.write("history_n", a.history_n, 1);
    f.write("history_rg", a.history_rg, 1);
    f.set("format", std::string("dustdem-aggregate"));
    f.set("schema_version", kAggregateSchemaVersion);
    f.set("generator", a.generator);
    f.set("n", static_cast<std::int64_t>(a.positions.size()));
    f.set("seed", static_cast<std::int64_t>(a.seed));
    f.set("program_version", file.program_version);
    f.set("radius", a.radius);
    f.set("material_name", file.material.name);
    f.set("gamma", file.material.surface_energy);
    f.set("young", file.material.young);
    f.set("poisson", file.material.poisson);
    f.set("density", file.material.density);
    f.set("xi_crit", file.material.xi_crit);
    const StructureReport& r = file.report;
    f.set("n_bonds", r.bonds);
    f.set("radius_of_gyration", r.radius_of_gyration);
    f.set("characteristic_radius", r.characteristic_radius);
    f.set("extent_x", r.extent.x);
    f.set("extent_y", r.extent.y);
    f.set("extent_z", r.extent.z);
    f.set("fractal_dimension", r.fractal_dimension);
    f.set("fractal_prefactor", r.fractal_prefactor);
    f.flush();
  });
}

AggregateFile read_aggregate_file(const std::string& path) {
  const auto f = h5::File::open_read(path);
  if (!f.has_attribute("format") || f.get_string("format") != "dustdem-aggregate")
    throw std::runtime_error(fmt::format("{}: not a dustdem aggregate file (attribute 'format' missing or different)", path));
  const auto version = f.get_int("schema_version");
  if (version != kAggregateSchemaVersion)
    throw std::runtime_error(fmt::format("{}: aggregate schema_version {} is not supported (this dustdem reads {})", path,
                                         version, kAggregateSchemaVersion));
  AggregateFile out;
  Aggregate& a = out.aggregate;
  a.generator = f.get_string("generator");
  a.seed = static_cast<std::uint64_t>(f.get_int("seed"));
  a.radius = f.get_double("radius");
  const auto n = f.get_int("n");
  // Shapes are checked against n before anything is allocated (h5.cpp also bounds every
  // dataset by the file size).
  if (n < 1) throw std::runtime_error(fmt::format("{}: attribute 'n' = {} is not a particle count", path, n));
  const std::size_t rows = f.rows("positions");
  if (static_cast<std::int64_t>(rows) != n)
    throw std::runtime_error(fmt::format("{}: field 'positions' has {} rows but attribute n = {}", path, rows, n));
  // Equal spheres that do not overlap touch at most 12 others: at most 6 n bonds.
  const std::size_t nb = f.rows("bonds");
  if (nb > 6 * rows)
    throw std::runtime_error(fmt::format("{}: field 'bonds' has {} rows, more than 6 n = {} touching pairs of {} spheres", path, nb,
                                         6 * rows, rows));
  const auto pos = f.read_doubles("positions", 3);
  a.positions.resize(rows);
  for (std::size_t k = 0; k < rows; ++k) {
    a.positions[k] = {pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]};
    if (!std::isfinite(pos[3 * k]) || !std::isfinite(pos[3 * k + 1]) || !std::isfinite(pos[3 * k + 2]))
      throw std::runtime_error(fmt::format("{}: field 'positions' row {} is not finite", path, k));
  }
  const auto bonds = f.read_int64s("bonds", 2);
  // Each pair once: a repeated or reversed row would become a second contact between the same
  // two particles (256 contacts for 255 pairs).
  std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> first_row;
  for (std::size_t k = 0; k < nb; ++k) {
    const Bond b{bonds[2 * k], bonds[2 * k + 1]};
    if (b.i < 0 || b.j < 0 || b.i >= n || b.j >= n || b.i == b.j)
      throw std::runtime_error(fmt::format("{}: field 'bonds' row {} = ({}, {}) is not a pair of particle ids", path, k, b.i, b.j));
    const auto [it, fresh] = first_row.emplace(std::minmax(b.i, b.j), k);
    if (!fresh) {
      const std::int64_t pi = bonds[2 * it->second], pj = bonds[2 * it->second + 1];
      throw std::runtime_error(fmt::format("{}: field 'bonds' rows {} = ({}, {}) and {} = ({}, {}) join the same two particles{}", path,
                                           it->second, pi, pj, k, b.i, b.j, pi == b.i ? "" : " (reversed)"));
    }
    a.bonds.push_back(b);
  }
  a.history_n = f.read_doubles("history_n", 1);
  a.history_rg = f.read_doubles("history_rg", 1);
  if (a.history_n.size() != a.history_rg.size())
    throw std::runtime_error(fmt::format("{}: field 'history_rg' has {} rows but 'history_n' has {}", path, a.history_rg.size(),
                                         a.history_n.size()));
  out.material.name = f.get_string("material_name");
  out.material.radius = a.radius;
  out.material.surface_energy = f.get_double("gamma");
  out.material.young = f.get_double("young");
  out.material.poisson = f.get_double("poisson");
  out.material.density = f.get_double("density");
  out.material.xi_crit = f.get_double("xi_crit");
  out.program_version = f.get_string("program_version");
  out.report = structure_report(a);
  return out;
}

}  // namespace dustdem
