#pragma once
// Shape of the aggregate (issue 15): positions unwrapped out of the periodic box along the
// contact network, and the gyration tensor with its principal values and asphericity.
// Pure functions of explicit inputs ([N,3] flat positions, stable ids, id pairs, box edge L).
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

namespace dustdem::analysis {

// Snapshot positions are wrapped into the box. Unwrapping walks the contact network breadth
// first from the smallest id (neighbours in ascending id order, so the result is a function
// of the snapshot alone): the root keeps its stored position and each newly reached particle
// gets its parent's unwrapped position plus the minimum-image contact vector. A particle the
// walk does not reach starts a new walk from the smallest id left (a separate cluster, whose
// image is the one of its root's stored position).
//
// While the network does not wrap around the box, every loop of contacts closes with
// minimum-image vectors and the unwrapped positions are those of the aggregate itself,
// whichever tree is walked. Once the network spans the box, some loop winds around it: a
// contact not in the tree then joins two particles whose unwrapped difference is its
// minimum-image vector plus a nonzero multiple of L (counted in `winding_contacts`). The
// unwrapped positions (and the gyration tensor below) are still defined, as those of the
// BFS tree, but they depend on the tree: another root or order gives other values. They then
// measure the spread of that tree, not the shape of a finite body.
struct Unwrapped {
  std::vector<Eigen::Vector3d> position;  // by row, as the input
  std::size_t clusters = 0;               // connected components (isolated particles count)
  std::size_t winding_contacts = 0;       // contacts closing a loop that winds around the box
};
Unwrapped unwrap_along_contacts(const std::vector<double>& position, const std::vector<std::int64_t>& id,
                                const std::vector<std::int64_t>& pairs, double L);

// S = (1/N) Σ (r_i − r̄)(r_i − r̄)ᵀ. Principal values λ1 ≤ λ2 ≤ λ3 (Eigen::SelfAdjointEigenSolver),
// R_g² = tr S = λ1 + λ2 + λ3, asphericity b = λ3 − (λ1 + λ2)/2 (Theodorou & Suter 1985):
// 0 for a sphere or a cube of points, R_g² for a straight rod; relative asphericity b / R_g²
// in [0, 1] (dimensionless, what is plotted). Empty input: all zero.
struct Gyration {
  Eigen::Vector3d principal = Eigen::Vector3d::Zero();  // ascending [m²]
  double Rg = 0;                                        // [m]
  double asphericity = 0;                               // b [m²]
  double relative_asphericity = 0;                      // b / R_g²
};
Gyration gyration_tensor(const std::vector<Eigen::Vector3d>& position);

}  // namespace dustdem::analysis
