#include "aggregate/structure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <unordered_map>

namespace dustdem {

double radius_of_gyration(const std::vector<Vec3>& positions) {
  Vec3 c;
  for (const auto& p : positions) c += p;
  c = (1.0 / static_cast<double>(positions.size())) * c;
  double s = 0;
  for (const auto& p : positions) s += dot(p - c, p - c);
  return std::sqrt(s / static_cast<double>(positions.size()));
}

namespace {

std::pair<Vec3, Vec3> bounds_of(const std::vector<Vec3>& positions) {
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (const auto& p : positions) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  return {lo, hi};
}

Vec3 extent_of(const std::vector<Vec3>& positions) {
  const auto [lo, hi] = bounds_of(positions);
  return hi - lo;
}

}  // namespace

Vec3 bounding_box_centre(const std::vector<Vec3>& positions) {
  const auto [lo, hi] = bounds_of(positions);
  return 0.5 * (lo + hi);
}

double initial_box_length(const std::vector<Vec3>& positions, double radius) {
  const Vec3 e = extent_of(positions);
  return std::max({e.x, e.y, e.z}) + 2 * radius;
}

StructureReport structure_report(const Aggregate& agg) {
  StructureReport r;
  r.n = static_cast<std::int64_t>(agg.positions.size());
  r.bonds = static_cast<std::int64_t>(agg.bonds.size());
  r.radius_of_gyration = radius_of_gyration(agg.positions);
  r.characteristic_radius = std::sqrt(5.0 / 3.0) * r.radius_of_gyration;
  r.extent = extent_of(agg.positions);
  // MODEL §9: least-squares fit of ln N = D_f ln(R_g/r1) + ln k0 over the stages with N ≥ 16.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (std::size_t k = 0; k < agg.history_n.size(); ++k) {
    if (agg.history_n[k] < 16) continue;
    const double x = std::log(agg.history_rg[k] / agg.radius), y = std::log(agg.history_n[k]);
    sx += x; sy += y; sxx += x * x; sxy += x * y; ++m;
  }
  if (m >= 2) {
    r.fractal_dimension = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    r.fractal_prefactor = std::exp((sy - r.fractal_dimension * sx) / m);
  }
  return r;
}

ContactCheck check_contacts(const Aggregate& agg) {
  const auto& pos = agg.positions;
  const double r1 = agg.radius, cell = 2 * r1 * (1 + 1e-6), tol = 1e-9 * r1;
  const auto n = static_cast<std::int64_t>(pos.size());
  const auto key = [&](std::int64_t a, std::int64_t b, std::int64_t c) {
    return (static_cast<std::uint64_t>(a + (1 << 20)) << 42) ^ (static_cast<std::uint64_t>(b + (1 << 20)) << 21) ^
           static_cast<std::uint64_t>(c + (1 << 20));
  };
  const auto coord = [&](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  std::unordered_map<std::uint64_t, std::vector<std::int64_t>> cells;
  for (std::int64_t k = 0; k < n; ++k) cells[key(coord(pos[k].x), coord(pos[k].y), coord(pos[k].z))].push_back(k);

  ContactCheck out;
  out.min_distance = std::numeric_limits<double>::infinity();
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t a = coord(pos[k].x), b = coord(pos[k].y), c = coord(pos[k].z);
    for (int da = -1; da <= 1; ++da)
      for (int db = -1; db <= 1; ++db)
        for (int dc = -1; dc <= 1; ++dc) {
          const auto it = cells.find(key(a + da, b + db, c + dc));
          if (it == cells.end()) continue;
          for (auto l : it->second) {
            if (l <= k) continue;
            const double d = norm(pos[k] - pos[l]);
            out.min_distance = std::min(out.min_distance, d);
            if (std::fabs(d - 2 * r1) < tol) ++out.touching_pairs;
          }
        }
  }
  out.bonds_touch = true;
  for (const auto& bd : agg.bonds)
    if (!(std::fabs(norm(pos[bd.i] - pos[bd.j]) - 2 * r1) < tol)) out.bonds_touch = false;
  // Tree: N − 1 bonds and one connected component (union-find).
  std::vector<std::int64_t> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::int64_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::int64_t components = n;
  for (const auto& bd : agg.bonds) {
    const auto ra = find(bd.i), rb = find(bd.j);
    if (ra != rb) { parent[ra] = rb; --components; }
  }
  out.bonds_form_tree = static_cast<std::int64_t>(agg.bonds.size()) == n - 1 && components == 1;
  out.touching_equals_bonds = out.touching_pairs == static_cast<std::int64_t>(agg.bonds.size());
  return out;
}

}  // namespace dustdem
