#include "analysis/snapshot_structure.hpp"

#include <stdexcept>

namespace dustdem::analysis {

SnapshotStructure structure_measures(const std::vector<double>& position, const std::vector<std::int64_t>& id,
                                     const std::vector<std::int64_t>& pairs, const std::vector<double>& F_jkr, double L) {
  if (pairs.size() != 2 * F_jkr.size()) throw std::invalid_argument("structure_measures: contact pairs and forces differ in number");
  if (position.size() != 3 * id.size()) throw std::invalid_argument("structure_measures: positions and ids differ in number");
  SnapshotStructure s;
  const auto normals = contact_normals(position, id, pairs, L);
  s.n_contacts = normals.size();
  s.contacts = fabric_tensor(normals);
  // Signed JKR forces, as issue 15 asks: with d ≈ 2r1 at every contact, Σ F n⊗n = (V/d) σ_jkr
  // (MODEL §7's virial), so this tensor is σ_jkr / tr σ_jkr and its anisotropy the stress
  // ratio q/(3p). Tensile contacts (F < 0) enter with their sign, so the eigenvalues may leave
  // [0, 1] and the anisotropy may exceed 1 where ⟨F⟩ is small beside the spread of F.
  s.forces = fabric_tensor(normals, F_jkr);
  const Unwrapped u = unwrap_along_contacts(position, id, pairs, L);
  s.shape = gyration_tensor(u.position);
  s.clusters = u.clusters;
  s.winding_contacts = u.winding_contacts;
  return s;
}

std::string structure_csv_columns() {
  return "R_1,R_2,R_3,fabric_anisotropy,RF_1,RF_2,RF_3,force_fabric_anisotropy,"
         "gyration_1_r1sq,gyration_2_r1sq,gyration_3_r1sq,Rg_r1,asphericity_r1sq,relative_asphericity,clusters,winding_contacts";
}

std::vector<double> structure_csv_row(const SnapshotStructure& s, double r1) {
  const Fabric& c = s.contacts;
  const Fabric& f = s.forces;
  const Gyration& g = s.shape;
  const double r1sq = r1 * r1;
  return {c.eigenvalues[0], c.eigenvalues[1], c.eigenvalues[2], c.anisotropy,
          f.eigenvalues[0], f.eigenvalues[1], f.eigenvalues[2], f.anisotropy,
          g.principal[0] / r1sq, g.principal[1] / r1sq, g.principal[2] / r1sq, g.Rg / r1, g.asphericity / r1sq, g.relative_asphericity,
          static_cast<double>(s.clusters), static_cast<double>(s.winding_contacts)};
}

}  // namespace dustdem::analysis
