// Fabric and shape measures (issue 15) on synthetic networks with known answers.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "analysis/fabric.hpp"
#include "analysis/gyration.hpp"
#include "analysis/snapshot_structure.hpp"

using namespace dustdem::analysis;
using Eigen::Vector3d;

namespace {

std::vector<std::int64_t> iota_ids(std::size_t n) {
  std::vector<std::int64_t> id(n);
  for (std::size_t k = 0; k < n; ++k) id[k] = static_cast<std::int64_t>(k);
  return id;
}

std::vector<double> flat(const std::vector<Vector3d>& p) {
  std::vector<double> out;
  for (const auto& r : p) out.insert(out.end(), {r[0], r[1], r[2]});
  return out;
}

void check_eigenvalues(const Fabric& f, double l1, double l2, double l3, double eps = 1e-12) {
  CHECK(f.eigenvalues[0] == doctest::Approx(l1).epsilon(eps).scale(1));
  CHECK(f.eigenvalues[1] == doctest::Approx(l2).epsilon(eps).scale(1));
  CHECK(f.eigenvalues[2] == doctest::Approx(l3).epsilon(eps).scale(1));
}

}  // namespace

TEST_CASE("minimum image: each component wrapped to [-L/2, L/2]") {
  const double L = 10;
  const Vector3d d = minimum_image(Vector3d(9, -6, 2), L);
  CHECK(d[0] == doctest::Approx(-1));
  CHECK(d[1] == doctest::Approx(4));
  CHECK(d[2] == doctest::Approx(2));
  CHECK(minimum_image(Vector3d(-23, 0, 0), L)[0] == doctest::Approx(-3));
}

TEST_CASE("id index: rows by stable id; a repeated or unknown id is an error") {
  const IdIndex index({7, 3, 5});
  CHECK(index.row(3) == 1);
  CHECK(index.row(5) == 2);
  CHECK_THROWS_AS(index.row(4), std::invalid_argument);
  CHECK_THROWS_AS(IdIndex({1, 2, 1}), std::invalid_argument);
}

TEST_CASE("isotropic fabric: contacts along +-x, +-y, +-z give R = I/3 and anisotropy 0") {
  // A centre particle 0 at the origin touching six neighbours at distance 2 along the axes.
  const std::vector<Vector3d> p = {{0, 0, 0}, {2, 0, 0}, {-2, 0, 0}, {0, 2, 0}, {0, -2, 0}, {0, 0, 2}, {0, 0, -2}};
  const std::vector<std::int64_t> pairs = {0, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6};
  const Fabric f = fabric_tensor(contact_normals(flat(p), iota_ids(7), pairs, 100.0));
  CHECK((f.tensor - Eigen::Matrix3d::Identity() / 3).cwiseAbs().maxCoeff() < 1e-15);
  check_eigenvalues(f, 1.0 / 3, 1.0 / 3, 1.0 / 3);
  CHECK(f.anisotropy == doctest::Approx(0).scale(1));
}

TEST_CASE("isotropic fabric: many directions spread evenly on the sphere give R = I/3") {
  // Fibonacci lattice: n_k with z_k = 1 − (2k + 1)/N and azimuth k·golden angle; its second
  // moments are those of the uniform density up to O(1/N).
  const int N = 20000;
  std::vector<Vector3d> normals;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int k = 0; k < N; ++k) {
    const double z = 1 - (2.0 * k + 1) / N, s = std::sqrt(1 - z * z);
    normals.emplace_back(s * std::cos(golden * k), s * std::sin(golden * k), z);
  }
  const Fabric f = fabric_tensor(normals);
  CHECK((f.tensor - Eigen::Matrix3d::Identity() / 3).cwiseAbs().maxCoeff() < 1e-3);
  CHECK(f.tensor.trace() == doctest::Approx(1));
  CHECK(f.anisotropy < 2e-3);
}

TEST_CASE("uniaxial fabric: every contact along z gives R = diag(0, 0, 1) and anisotropy 1") {
  // A column of four particles along z (spacing 2): three contacts, all along +z.
  const std::vector<Vector3d> p = {{1, 1, 0}, {1, 1, 2}, {1, 1, 4}, {1, 1, 6}};
  const Fabric f = fabric_tensor(contact_normals(flat(p), iota_ids(4), {0, 1, 1, 2, 3, 2}, 100.0));
  CHECK(f.tensor(2, 2) == doctest::Approx(1));
  CHECK(f.tensor.cwiseAbs().sum() == doctest::Approx(1));  // no other entry
  check_eigenvalues(f, 0, 0, 1);
  // dev(R) = diag(−1/3, −1/3, 2/3): 3/2 · (1/9 + 1/9 + 4/9) = 1.
  CHECK(f.anisotropy == doctest::Approx(1));
}

TEST_CASE("planar and triaxial fabrics: the anisotropy formula on hand-computed tensors") {
  const std::vector<Vector3d> x = {{1, 0, 0}}, y = {{0, -1, 0}}, z = {{0, 0, 1}};
  // Normals evenly in the x-y plane: R = diag(1/2, 1/2, 0), dev = (1/6, 1/6, −1/3),
  // 3/2 · (1/36 + 1/36 + 1/9) = 1/4 → a = 1/2.
  const Fabric planar = fabric_tensor({x[0], y[0], -x[0], -y[0]});
  check_eigenvalues(planar, 0, 0.5, 0.5);
  CHECK(planar.anisotropy == doctest::Approx(0.5));
  // 5 contacts along x, 3 along y, 2 along z: R = diag(0.5, 0.3, 0.2),
  // dev = (1/6, −1/30, −2/15), dev:dev = 42/900, a = sqrt(3/2 · 42/900) = sqrt(0.07).
  std::vector<Vector3d> n;
  for (int k = 0; k < 5; ++k) n.push_back(x[0]);
  for (int k = 0; k < 3; ++k) n.push_back(y[0]);
  for (int k = 0; k < 2; ++k) n.push_back(z[0]);
  const Fabric tri = fabric_tensor(n);
  check_eigenvalues(tri, 0.2, 0.3, 0.5);
  CHECK(tri.anisotropy == doctest::Approx(std::sqrt(0.07)));
  // The anisotropy depends on the shape of R only: the same tensor rotated gives the same a.
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  CHECK(deviatoric_anisotropy(rot * tri.tensor * rot.transpose()) == doctest::Approx(std::sqrt(0.07)));
  // And not on its scale (a weighted sum need not have unit trace).
  CHECK(deviatoric_anisotropy(4.0 * tri.tensor) == doctest::Approx(std::sqrt(0.07)));
  // No contacts: undefined.
  const Fabric none = fabric_tensor({});
  CHECK(std::isnan(none.anisotropy));
  CHECK(none.tensor.isZero());
}

TEST_CASE("axisymmetric normal density E = (1/4pi)[1 + a_c (3 cos^2 theta - 1)]: R_3 - R_1 = a = (2/5) a_c") {
  // The link between this anisotropy and the second-order harmonic coefficient a_c of the
  // literature (fabric.hpp): integrate the density on a (θ, ϕ) midpoint grid, each normal
  // weighted by E sinθ dθ dϕ. Analytically ⟨cos²θ⟩ = 1/3 + (4/15) a_c and
  // ⟨sin²θ cos²ϕ⟩ = 1/3 − (2/15) a_c, so R_3 − R_1 = (6/15) a_c.
  const double a_c = 0.3;
  const int nt = 400, np = 400;
  std::vector<Vector3d> normals;
  std::vector<double> w;
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < np; ++j) {
      const double t = std::numbers::pi * (i + 0.5) / nt, ph = 2 * std::numbers::pi * (j + 0.5) / np;
      normals.emplace_back(std::sin(t) * std::cos(ph), std::sin(t) * std::sin(ph), std::cos(t));
      w.push_back((1 + a_c * (3 * std::cos(t) * std::cos(t) - 1)) * std::sin(t));
    }
  const Fabric f = fabric_tensor(normals, w);
  check_eigenvalues(f, 1.0 / 3 - 2 * a_c / 15, 1.0 / 3 - 2 * a_c / 15, 1.0 / 3 + 4 * a_c / 15, 1e-4);
  CHECK(f.anisotropy == doctest::Approx(0.4 * a_c).epsilon(1e-4));
}

TEST_CASE("a contact across the periodic face gets the minimum-image normal") {
  const double L = 20;
  // a just inside the −x face, b just inside the +x face: 1.9 apart through the face,
  // 18.1 apart inside the box. x_b − x_a = 18.1 → −1.9: the normal from a to b is −x.
  const std::vector<double> pos = {9.95, 3, -2, -9.95, 3, -2};  // rows: b (id 4), a (id 9)
  const auto n = contact_normals(pos, {4, 9}, {9, 4}, L);
  REQUIRE(n.size() == 1);
  CHECK(n[0][0] == doctest::Approx(-1));
  CHECK(n[0][1] == doctest::Approx(0).scale(1));
  CHECK(n[0][2] == doctest::Approx(0).scale(1));
  // Diagonally through an edge of the box: (Δx, Δy) = (−1.9, +1.9) → (−1, 1, 0)/√2.
  const auto d = contact_normals({9.95, -9.95, 0, -9.95, 9.95, 0}, {0, 1}, {1, 0}, L);
  CHECK(d[0][0] == doctest::Approx(-std::sqrt(0.5)));
  CHECK(d[0][1] == doctest::Approx(std::sqrt(0.5)));
  CHECK_THROWS_AS(contact_normals(pos, {4, 9}, {9, 5}, L), std::invalid_argument);  // id 5 is no particle
  CHECK_THROWS_AS(contact_normals({1, 1, 1, 1, 1, 1}, {0, 1}, {0, 1}, L), std::invalid_argument);  // coincident
}

TEST_CASE("force-weighted fabric: two directions with different forces") {
  // Two contacts along x carrying F = 3, one along z carrying F = 1:
  // ⟨n⊗n⟩ = diag(2/3, 0, 1/3), Σ F n⊗n / Σ F = diag(6/7, 0, 1/7).
  const std::vector<Vector3d> n = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}};
  const Fabric plain = fabric_tensor(n), forced = fabric_tensor(n, {3, 3, 1});
  check_eigenvalues(plain, 0, 1.0 / 3, 2.0 / 3);
  check_eigenvalues(forced, 0, 1.0 / 7, 6.0 / 7);
  CHECK(forced.tensor(0, 0) == doctest::Approx(6.0 / 7));
  CHECK(forced.tensor(2, 2) == doctest::Approx(1.0 / 7));
  // dev = (11/21, −7/21, −4/21), dev:dev = 186/441: a = sqrt(279)/21.
  CHECK(forced.anisotropy == doctest::Approx(std::sqrt(279.0) / 21));
  // dev = (1/3, −1/3, 0): a = sqrt(3/2 · 2/9) = 1/√3.
  CHECK(plain.anisotropy == doctest::Approx(1 / std::sqrt(3.0)));
  // Equal forces change nothing; a tensile contact enters with its sign: (3, 3, −1) gives
  // Σ F n⊗n / Σ F = diag(6/5, 0, −1/5) (still unit trace).
  CHECK((fabric_tensor(n, {2, 2, 2}).tensor - plain.tensor).cwiseAbs().maxCoeff() < 1e-15);
  check_eigenvalues(fabric_tensor(n, {3, 3, -1}), -0.2, 0, 1.2);
  CHECK(std::isnan(fabric_tensor(n, {1, 1, -2}).anisotropy));  // Σ F = 0
  CHECK_THROWS_AS(fabric_tensor(n, {1, 2}), std::invalid_argument);
}

TEST_CASE("gyration tensor of a straight chain: (0, 0, (N^2 - 1)/12 (2r)^2), asphericity = R_g^2") {
  // N spheres of radius r at spacing 2r along a skew direction: the one nonzero principal value
  // is the variance of the positions along the chain, s² (N² − 1)/12 with s = 2r.
  const int N = 9;
  const double r = 0.5, s = 2 * r;
  const Vector3d dir = Vector3d(1, 2, 2) / 3, start(3, -1, 4);
  std::vector<Vector3d> p;
  for (int k = 0; k < N; ++k) p.push_back(start + k * s * dir);
  const Gyration g = gyration_tensor(p);
  const double l3 = (N * N - 1) / 12.0 * s * s;
  CHECK(g.principal[0] == doctest::Approx(0).scale(1));
  CHECK(g.principal[1] == doctest::Approx(0).scale(1));
  CHECK(g.principal[2] == doctest::Approx(l3));
  CHECK(g.Rg == doctest::Approx(std::sqrt(l3)));
  CHECK(g.asphericity == doctest::Approx(l3));
  CHECK(g.relative_asphericity == doctest::Approx(1));
  // The eight corners of a cube (±1)³: S = I, b = 0.
  std::vector<Vector3d> cube;
  for (int k = 0; k < 8; ++k) cube.emplace_back(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
  const Gyration c = gyration_tensor(cube);
  CHECK(c.principal[0] == doctest::Approx(1));
  CHECK(c.principal[2] == doctest::Approx(1));
  CHECK(c.asphericity == doctest::Approx(0).scale(1));
  CHECK(c.Rg == doctest::Approx(std::sqrt(3.0)));
  // A square of side 2 in a plane: λ = (0, 1, 1), b = 1 − 1/2.
  const Gyration sq = gyration_tensor({{1, 1, 0}, {1, -1, 0}, {-1, 1, 0}, {-1, -1, 0}});
  CHECK(sq.principal[0] == doctest::Approx(0).scale(1));
  CHECK(sq.asphericity == doctest::Approx(0.5));
  CHECK(sq.relative_asphericity == doctest::Approx(0.25));
}

TEST_CASE("unwrapping a chain that crosses the periodic face gives back the straight chain") {
  // A chain of N = 8 spheres (spacing 2) along x from x = 5 in a box of edge 20 centred on 0:
  // the last five have crossed the +x face and are stored at x − 20. Rows shuffled.
  const int N = 8;
  const double L = 20;
  std::vector<Vector3d> wrapped(N);
  std::vector<std::int64_t> id(N);
  const int row_of_id[N] = {3, 6, 0, 7, 1, 5, 2, 4};
  for (int k = 0; k < N; ++k) {
    Vector3d r(5 + 2.0 * k, 1, 2);
    r[0] -= L * std::nearbyint(r[0] / L);
    wrapped[row_of_id[k]] = r;
    id[row_of_id[k]] = k;
  }
  CHECK(wrapped[row_of_id[7]][0] == doctest::Approx(-1));  // really wrapped
  std::vector<std::int64_t> pairs;
  for (int k = N - 1; k > 0; --k) pairs.insert(pairs.end(), {k, k - 1});  // any order, either way round
  const Unwrapped u = unwrap_along_contacts(flat(wrapped), id, pairs, L);
  CHECK(u.clusters == 1);
  CHECK(u.winding_contacts == 0);
  for (int k = 0; k < N; ++k) CHECK(u.position[row_of_id[k]][0] == doctest::Approx(5 + 2.0 * k));  // id 0 (the root) stays
  // Its gyration tensor is the straight chain's; the wrapped positions' is not.
  const double l3 = (N * N - 1) / 12.0 * 4;
  CHECK(gyration_tensor(u.position).principal[2] == doctest::Approx(l3));
  CHECK(gyration_tensor(wrapped).principal[2] > 1.5 * l3);  // 39.75 against 21
}

TEST_CASE("unwrapping: separate clusters, and a ring that winds around the box") {
  const double L = 8;
  // Two pairs and an isolated particle: three clusters, none winding.
  const std::vector<double> pos = {0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 3, 2, -3, -3, -3};
  const Unwrapped sep = unwrap_along_contacts(pos, {0, 1, 2, 3, 4}, {0, 1, 2, 3}, L);
  CHECK(sep.clusters == 3);
  CHECK(sep.winding_contacts == 0);
  CHECK(sep.position[4][0] == doctest::Approx(-3));
  // Four particles at x = 0, 2, −4 (= 4), −2 joined in a ring 0-1-2-3-0 along x: the ring
  // winds once around the box. The BFS tree from id 0 (neighbours 1 and 3, then 2 from 1)
  // puts them at 0, 2, 4, −2, and the contact 2-3 closes the loop with a gap of one box edge.
  // The positions are those of this tree: another root would give another gyration tensor.
  const Unwrapped ring = unwrap_along_contacts({0, 0, 0, 2, 0, 0, -4, 0, 0, -2, 0, 0}, {0, 1, 2, 3}, {0, 1, 1, 2, 2, 3, 3, 0}, L);
  CHECK(ring.clusters == 1);
  CHECK(ring.winding_contacts == 1);
  CHECK(ring.position[1][0] == doctest::Approx(2));
  CHECK(ring.position[2][0] == doctest::Approx(4));
  CHECK(ring.position[3][0] == doctest::Approx(-2));
}

TEST_CASE("structure measures of a snapshot: one call, one CSV row matching the columns") {
  // An L-shaped trimer 0-1-2 (1 at the corner) across the +y face, forces 2 (x) and 1 (y).
  const double L = 10, r1 = 0.5;
  const std::vector<double> pos = {-1, 4.5, 0, 0, 4.5, 0, 0, -4.5, 0};  // 2 is at y = 5.5 unwrapped
  const SnapshotStructure s = structure_measures(pos, {0, 1, 2}, {0, 1, 1, 2}, {2.0, 1.0}, L);
  CHECK(s.n_contacts == 2);
  check_eigenvalues(s.contacts, 0, 0.5, 0.5);
  check_eigenvalues(s.forces, 0, 1.0 / 3, 2.0 / 3);
  CHECK(s.clusters == 1);
  // Unwrapped: (−1, 4.5), (0, 4.5), (0, 5.5); mean (−1/3, 14.5/3). S_xx = S_yy = 2/9,
  // S_xy = 1/9: the eigenvalues of [[2/9, 1/9], [1/9, 2/9]] are 1/9 and 3/9 (and S_zz = 0).
  CHECK(s.shape.principal[1] == doctest::Approx(1.0 / 9));
  CHECK(s.shape.principal[2] == doctest::Approx(3.0 / 9));
  const auto row = structure_csv_row(s, r1);
  std::size_t commas = 0;
  for (char c : structure_csv_columns()) commas += c == ',';
  CHECK(row.size() == commas + 1);
  CHECK(row[10] == doctest::Approx(3.0 / 9 / (r1 * r1)));  // gyration_3_r1sq
  CHECK_THROWS_AS(structure_measures(pos, {0, 1, 2}, {0, 1, 1, 2}, {2.0}, L), std::invalid_argument);
}
