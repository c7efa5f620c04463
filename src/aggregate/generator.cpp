// Ballistic aggregation, MODEL §9: BCCA (equal-size cluster pairs) and BPCA (one monomer at
// a time), hit-and-stick with rejection of misses. The first-contact search projects the
// target cluster onto the plane ⟂ the approach direction and bins it in a 2-D grid of cell
// 2r1, so each travelling monomer only meets the targets within 2r1 of its path.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "aggregate/aggregate.hpp"
#include "aggregate/structure.hpp"
#include "quaternion.hpp"
#include "util/random.hpp"

namespace dustdem {

namespace {

struct Cluster {
  std::vector<std::int64_t> members;  // global particle indices
};

Vec3 centre_of_mass(const std::vector<Vec3>& pos, const std::vector<std::int64_t>& members) {
  Vec3 c;
  for (auto k : members) c += pos[k];
  return (1.0 / static_cast<double>(members.size())) * c;
}

double outer_radius(const std::vector<Vec3>& pos, const std::vector<std::int64_t>& members, Vec3 com) {
  double r2 = 0;
  for (auto k : members) r2 = std::max(r2, dot(pos[k] - com, pos[k] - com));
  return std::sqrt(r2);
}

// Uniformly random rotation (Shoemake's method).
Quat random_rotation(Rng& rng) {
  const double u1 = rng.uniform(), u2 = 2 * std::numbers::pi * rng.uniform(), u3 = 2 * std::numbers::pi * rng.uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return {a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)};
}

// A's centres projected on the plane ⟂ u, binned (CSR) in square cells of edge 2r1.
class ProjectedGrid {
 public:
  void build(const std::vector<Vec3>& pos, const std::vector<std::int64_t>& members, Vec3 e1, Vec3 e2, double cell) {
    cell_ = cell;
    double lo1 = std::numeric_limits<double>::max(), lo2 = lo1, hi1 = -lo1, hi2 = -lo1;
    p1_.resize(members.size());
    p2_.resize(members.size());
    for (std::size_t k = 0; k < members.size(); ++k) {
      p1_[k] = dot(pos[members[k]], e1);
      p2_[k] = dot(pos[members[k]], e2);
      lo1 = std::min(lo1, p1_[k]); hi1 = std::max(hi1, p1_[k]);
      lo2 = std::min(lo2, p2_[k]); hi2 = std::max(hi2, p2_[k]);
    }
    lo1_ = lo1;
    lo2_ = lo2;
    n1_ = static_cast<std::int64_t>((hi1 - lo1) / cell) + 1;
    n2_ = static_cast<std::int64_t>((hi2 - lo2) / cell) + 1;
    start_.assign(static_cast<std::size_t>(n1_ * n2_ + 1), 0);
    cell_of_.resize(members.size());
    for (std::size_t k = 0; k < members.size(); ++k) {
      cell_of_[k] = index(cell_coord(p1_[k], lo1_), cell_coord(p2_[k], lo2_));
      ++start_[cell_of_[k] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(members.size());
    fill_ = start_;
    for (std::size_t k = 0; k < members.size(); ++k) order_[fill_[cell_of_[k]]++] = static_cast<std::int64_t>(k);
  }
  // Calls f(local index k) for every A centre whose projection may lie within 2r1 of (q1, q2).
  template <class F>
  void for_candidates(double q1, double q2, F&& f) const {
    const std::int64_t c1 = cell_coord(q1, lo1_), c2 = cell_coord(q2, lo2_);
    for (std::int64_t a = std::max<std::int64_t>(c1 - 1, 0); a <= std::min(c1 + 1, n1_ - 1); ++a)
      for (std::int64_t b = std::max<std::int64_t>(c2 - 1, 0); b <= std::min(c2 + 1, n2_ - 1); ++b) {
        const std::int64_t c = index(a, b);
        for (std::int64_t s = start_[c]; s < start_[c + 1]; ++s) f(order_[s]);
      }
  }

 private:
  std::int64_t cell_coord(double p, double lo) const { return static_cast<std::int64_t>(std::floor((p - lo) / cell_)); }
  std::int64_t index(std::int64_t a, std::int64_t b) const { return a * n2_ + b; }
  double cell_ = 0, lo1_ = 0, lo2_ = 0;
  std::int64_t n1_ = 0, n2_ = 0;
  std::vector<double> p1_, p2_;
  std::vector<std::int64_t> start_, fill_, order_, cell_of_;
};

// MODEL §9 steps 2a-2f: B (translated so both COMs sit at the origin) approaches A along u
// with offset b until first contact; B's particles are moved in place. Returns the bond.
Bond merge_pair(std::vector<Vec3>& pos, const Cluster& A, const Cluster& B, double r1, Rng& rng, ProjectedGrid& grid) {
  const Vec3 ca = centre_of_mass(pos, A.members), cb = centre_of_mass(pos, B.members);
  const Mat3 rot = rotation_matrix(random_rotation(rng));
  for (auto k : A.members) pos[k] -= ca;
  for (auto k : B.members) pos[k] = apply(rot, pos[k] - cb);
  const double reach = outer_radius(pos, A.members, Vec3{}) + outer_radius(pos, B.members, Vec3{}) + 2 * r1;
  const double four_r2 = 4 * r1 * r1;
  for (;;) {
    const Vec3 u = rng.unit_vector();
    const Vec3 helper = std::fabs(u.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 e1 = normalized(cross(u, helper)), e2 = cross(u, e1);
    const double rad = reach * std::sqrt(rng.uniform()), ang = 2 * std::numbers::pi * rng.uniform();
    const Vec3 b = (rad * std::cos(ang)) * e1 + (rad * std::sin(ang)) * e2;
    grid.build(pos, A.members, e1, e2, 2 * r1);
    double t_star = std::numeric_limits<double>::infinity();
    Bond bond{-1, -1};
    for (auto jq : B.members) {
      const Vec3 q = pos[jq] + b;
      grid.for_candidates(dot(q, e1), dot(q, e2), [&](std::int64_t ka) {
        const std::int64_t ip = A.members[ka];
        const Vec3 w = pos[ip] - q;
        const double wu = dot(w, u), disc = wu * wu - dot(w, w) + four_r2;
        if (disc < 0) return;
        const double t = wu - std::sqrt(disc);
        if (t < t_star) { t_star = t; bond = {ip, jq}; }
      });
    }
    if (bond.i < 0) continue;  // miss: redraw u and b (MODEL §9 step 2e)
    const Vec3 shift = b + t_star * u;
    for (auto k : B.members) pos[k] += shift;
    return bond;
  }
}

void recentre(std::vector<Vec3>& pos, const std::vector<std::int64_t>& members) {
  const Vec3 c = centre_of_mass(pos, members);
  for (auto k : members) pos[k] -= c;
}

double cluster_rg(const std::vector<Vec3>& pos, const std::vector<std::int64_t>& members) {
  const Vec3 c = centre_of_mass(pos, members);
  double s = 0;
  for (auto k : members) s += dot(pos[k] - c, pos[k] - c);
  return std::sqrt(s / static_cast<double>(members.size()));
}

Aggregate generate_bcca(std::int64_t n, std::uint64_t seed, double r1) {
  Aggregate agg;
  agg.positions.assign(static_cast<std::size_t>(n), Vec3{});
  std::vector<Cluster> clusters(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k) clusters[k].members = {k};
  std::uint64_t level = 0;
  while (clusters.size() > 1) {
    ++level;
    Rng shuffle = Rng::stream(seed, level, 0);
    for (std::size_t k = clusters.size() - 1; k > 0; --k) std::swap(clusters[k], clusters[shuffle.below(k + 1)]);
    const std::size_t pairs = clusters.size() / 2;
    std::vector<Cluster> merged(pairs);
    std::vector<Bond> bonds(pairs);
    std::vector<double> rg(pairs);
#pragma omp parallel
    {
      ProjectedGrid grid;
#pragma omp for schedule(dynamic, 1)
      for (std::size_t p = 0; p < pairs; ++p) {
        Rng rng = Rng::stream(seed, level, p + 1);  // one stream per merge: thread-count independent
        const Cluster& A = clusters[2 * p];
        const Cluster& B = clusters[2 * p + 1];
        bonds[p] = merge_pair(agg.positions, A, B, r1, rng, grid);
        merged[p].members = A.members;
        merged[p].members.insert(merged[p].members.end(), B.members.begin(), B.members.end());
        recentre(agg.positions, merged[p].members);
        rg[p] = cluster_rg(agg.positions, merged[p].members);
      }
    }
    agg.bonds.insert(agg.bonds.end(), bonds.begin(), bonds.end());
    double mean_log = 0;
    for (double r : rg) mean_log += std::log(r);
    agg.history_n.push_back(static_cast<double>(merged[0].members.size()));
    agg.history_rg.push_back(std::exp(mean_log / static_cast<double>(pairs)));
    clusters = std::move(merged);
  }
  return agg;
}

Aggregate generate_bpca(std::int64_t n, std::uint64_t seed, double r1) {
  Aggregate agg;
  agg.positions.assign(static_cast<std::size_t>(n), Vec3{});
  Cluster grown{{0}};
  ProjectedGrid grid;
  Rng rng = Rng::stream(seed, 0, 0);
  std::int64_t next_record = 2;
  for (std::int64_t k = 1; k < n; ++k) {
    const Cluster monomer{{k}};
    agg.bonds.push_back(merge_pair(agg.positions, grown, monomer, r1, rng, grid));
    grown.members.push_back(k);
    if (k + 1 == next_record || k + 1 == n) {
      recentre(agg.positions, grown.members);
      agg.history_n.push_back(static_cast<double>(k + 1));
      agg.history_rg.push_back(cluster_rg(agg.positions, grown.members));
      next_record *= 2;
    }
  }
  recentre(agg.positions, grown.members);
  return agg;
}

}  // namespace

Aggregate generate_aggregate(AggregateType type, std::int64_t n, std::uint64_t seed, double radius) {
  if (n < 2) throw std::invalid_argument(fmt::format("aggregate: N must be at least 2, got {}", n));
  if (type == AggregateType::Bcca && (n & (n - 1)) != 0)
    throw std::invalid_argument(fmt::format("aggregate: BCCA needs N = 2^k, got N = {}", n));
  if (!(radius > 0 && std::isfinite(radius)))
    throw std::invalid_argument(fmt::format("aggregate: radius must be positive, got {}", radius));
  Aggregate agg = type == AggregateType::Bcca ? generate_bcca(n, seed, radius) : generate_bpca(n, seed, radius);
  agg.generator = type == AggregateType::Bcca ? "bcca" : "bpca";
  agg.seed = seed;
  agg.radius = radius;
  return agg;
}

}  // namespace dustdem
