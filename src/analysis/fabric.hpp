#pragma once
// Contact fabric of a snapshot (issue 15): the contact-normal tensor R = ⟨n⊗n⟩ (Satake 1982;
// Oda 1982), its force-weighted form, and one scalar deviatoric anisotropy. Pure functions of
// explicit inputs; positions are [N,3] flat as stored in the snapshot, contacts are pairs of
// particle ids (not rows), the box is periodic and cubic with edge L.
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include <Eigen/Dense>

namespace dustdem::analysis {

// x_b − x_a wrapped to the nearest image: each component of d minus L·round(d/L), so
// |d_c| ≤ L/2 (exact for any contact, whose length 2r1 − δ is far below L/2).
Eigen::Vector3d minimum_image(const Eigen::Vector3d& d, double L);

// Row of each stable particle id (id[row], any order, as stored). Throws std::invalid_argument
// on a repeated id, and from row() on an id that is not a particle.
class IdIndex {
 public:
  explicit IdIndex(const std::vector<std::int64_t>& id);
  std::size_t row(std::int64_t id) const;

 private:
  std::unordered_map<std::int64_t, std::size_t> rows_;
};

// Unit normal of each contact (a, b): the minimum image of x_b − x_a, normalised. Throws
// std::invalid_argument on an id that is not a particle, or two coincident centres.
std::vector<Eigen::Vector3d> contact_normals(const std::vector<double>& position, const std::vector<std::int64_t>& id,
                                             const std::vector<std::int64_t>& pairs, double L);

struct Fabric {
  Eigen::Matrix3d tensor = Eigen::Matrix3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // ascending
  double anisotropy = std::numeric_limits<double>::quiet_NaN();  // deviatoric_anisotropy(tensor)
};

// Scalar anisotropy of a symmetric tensor T with tr T ≠ 0:
//   a = sqrt(3/2 · dev(T̂):dev(T̂)),  T̂ = T / tr T,  dev(T̂) = T̂ − I/3,
// the deviatoric invariant (the form of the von Mises equivalent stress) of the normalised
// fabric. Chosen because, for R = ⟨n⊗n⟩ of any contact set, it lies in [0, 1]: 0 for an
// isotropic fabric (R = I/3), 1 when every contact is along one direction, 1/2 for normals
// spread evenly in a plane; for an axisymmetric fabric (principal values R_axial and twice
// R_transverse) it is |R_axial − R_transverse| = R_3 − R_1. It needs no model of the normal
// density E(n). Its link to the usual one: the second-order expansion
// E(n) = (1/4π)[1 + a_ij n_i n_j], a_ij = (15/2) dev(R) (Ouadfel & Rothenburg 2001, the 3D
// form of the Fourier expansion of Rothenburg & Bathurst 1989), written for the axisymmetric
// case as E = (1/4π)[1 + a_c (3 cos²θ − 1)], gives R_axial − R_transverse = (2/5) a_c, so
// a_c = (5/2) a (checked in tests/test_fabric.cpp by integrating that density). For weights
// of both signs (the force-weighted fabric) the bound [0, 1] no longer holds. NaN for
// tr T = 0 (no contacts: undefined).
double deviatoric_anisotropy(const Eigen::Matrix3d& T);

// R = Σ w_k n_k⊗n_k / Σ w_k with its sorted eigenvalues (Eigen::SelfAdjointEigenSolver) and
// anisotropy; an empty weights vector means w_k = 1 (R = ⟨n⊗n⟩). tr R = 1 whenever Σ w ≠ 0.
// No contacts (or Σ w = 0): zero tensor and eigenvalues, NaN anisotropy.
Fabric fabric_tensor(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights = {});

}  // namespace dustdem::analysis
