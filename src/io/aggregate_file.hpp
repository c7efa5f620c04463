#pragma once
// The aggregate file (HDF5), schema "dustdem-aggregate" version 1:
//   /positions  float64 [N,3]  monomer centres [m], centre of mass at the origin
//   /bonds      int64   [N-1,2] touching pairs (particle ids = row numbers of /positions)
//   /history_n, /history_rg float64 [K] cluster size and R_g [m] per level / growth stage
//   root attributes: format, schema_version, generator, n, seed, program_version, radius,
//   material_name, gamma, young, poisson, density, xi_crit, and the structure report:
//   radius_of_gyration, characteristic_radius, extent_x/y/z, fractal_dimension,
//   fractal_prefactor, n_bonds.
#include <string>

#include "aggregate/aggregate.hpp"
#include "aggregate/structure.hpp"
#include "model/material.hpp"

namespace dustdem {

inline constexpr std::int64_t kAggregateSchemaVersion = 1;

struct AggregateFile {
  Aggregate aggregate;
  MaterialInputs material;
  StructureReport report;
  std::string program_version;
};

void write_aggregate_file(const std::string& path, const AggregateFile& file, bool overwrite);
// Throws std::runtime_error naming the file and field for foreign, truncated or inconsistent files.
AggregateFile read_aggregate_file(const std::string& path);

}  // namespace dustdem
