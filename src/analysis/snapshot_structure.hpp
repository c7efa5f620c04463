#pragma once
// The fabric and shape measures of one snapshot (issue 15), as one call and one CSV row, so
// analyze_run only appends them to analysis/snapshot_stats.csv.
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/fabric.hpp"
#include "analysis/gyration.hpp"

namespace dustdem::analysis {

struct SnapshotStructure {
  std::size_t n_contacts = 0;
  Fabric contacts;  // R = ⟨n⊗n⟩
  Fabric forces;    // Σ F n⊗n / Σ F with F = F_jkr (see structure_measures)
  Gyration shape;   // of the positions unwrapped along the contacts
  std::size_t clusters = 0, winding_contacts = 0;
};

// position [N,3] flat, id [N], pairs [Nc,2] ids, F_jkr [Nc] (positive repulsive), box edge L.
SnapshotStructure structure_measures(const std::vector<double>& position, const std::vector<std::int64_t>& id,
                                     const std::vector<std::int64_t>& pairs, const std::vector<double>& F_jkr, double L);

// Column names (comma-separated, no leading comma) and the matching values; lengths in r1.
std::string structure_csv_columns();
std::vector<double> structure_csv_row(const SnapshotStructure& s, double r1);

}  // namespace dustdem::analysis
