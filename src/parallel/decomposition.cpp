#include "parallel/decomposition.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace dustdem {

ProcessorGrid processor_grid(int ranks) {
  if (ranks < 1) throw std::invalid_argument("processor grid: ranks must be >= 1");
  ProcessorGrid best{ranks, 1, 1};
  double best_spread = ranks;
  for (int nz = 1; nz * nz * nz <= ranks; ++nz) {
    if (ranks % nz) continue;
    for (int ny = nz; ny * ny <= ranks / nz; ++ny) {
      if ((ranks / nz) % ny) continue;
      const int nx = ranks / nz / ny;
      const double spread = static_cast<double>(nx) / nz;  // the most cubic: smallest nx/nz
      if (spread < best_spread) { best_spread = spread; best = {nx, ny, nz}; }
    }
  }
  return best;
}

namespace {

// n parts of each group of values (group g: this rank's values, sorted): cuts[g][0] = 0,
// cuts[g][n] = 1, and cut k with i = clamp(k m_g / n, 1, m_g − 1) of the group's m_g values
// (over all ranks) below it, found by bisection with one sum over the ranks per round for all
// cuts at once. The bisection halves the values while the bracket is wider than 1e-9, then
// the bit patterns of the doubles (ordered as the values are): about 20–30 rounds on an
// aggregate, at most ~30 + 62 whatever the values — halving values alone would take ~1075
// near 0, where the clamp into the box piles particles up at exactly 0.
// Where repeated values allow no cut with exactly i below, it ends on the smallest double
// above the run of ties (more than i below). Equal parts where a group has fewer than 2 values.
std::vector<std::vector<double>> quantile_cuts(const std::vector<std::vector<double>>& groups, int n,
                                               const Decomposition::SumOverRanks& sum) {
  const std::size_t G = groups.size(), K = static_cast<std::size_t>(n);
  std::vector<std::int64_t> local(G);
  for (std::size_t g = 0; g < G; ++g) local[g] = static_cast<std::int64_t>(groups[g].size());
  const std::vector<std::int64_t> m = sum(local);
  // One query per inner cut: its target count and bracket [lo, hi] of bit patterns, with
  // fewer than `target` values below lo and more than `target` below hi until it is done.
  struct Query {
    std::int64_t target = 0;
    std::uint64_t lo = std::bit_cast<std::uint64_t>(0.0), hi = std::bit_cast<std::uint64_t>(1.0);
    bool done = false;
    std::uint64_t mid() const {
      const double a = std::bit_cast<double>(lo), b = std::bit_cast<double>(hi);
      return b - a > 1e-9 ? std::bit_cast<std::uint64_t>(0.5 * (a + b)) : lo + (hi - lo) / 2;
    }
  };
  std::vector<Query> q(G * (K - 1));
  for (std::size_t g = 0; g < G; ++g)
    for (std::size_t k = 1; k < K; ++k) {
      auto& x = q[g * (K - 1) + k - 1];
      x.target = std::clamp<std::int64_t>(static_cast<std::int64_t>(k) * m[g] / n, 1, std::max<std::int64_t>(1, m[g] - 1));
      if (m[g] < 2) { x.done = true; x.hi = std::bit_cast<std::uint64_t>(static_cast<double>(k) / n); }
    }
  std::vector<std::int64_t> below(q.size());
  // Every rank takes the same rounds: the decisions rest on the summed counts alone.
  while (!std::all_of(q.begin(), q.end(), [](const Query& x) { return x.done; })) {
    for (std::size_t j = 0; j < q.size(); ++j) {
      const auto& v = groups[j / (K - 1)];
      below[j] = q[j].done ? 0 : std::lower_bound(v.begin(), v.end(), std::bit_cast<double>(q[j].mid())) - v.begin();
    }
    const std::vector<std::int64_t> total = sum(below);
    for (std::size_t j = 0; j < q.size(); ++j) {
      auto& x = q[j];
      if (x.done) continue;
      if (total[j] == x.target) { x.hi = x.mid(); x.done = true; continue; }
      (total[j] < x.target ? x.lo : x.hi) = x.mid();
      if (x.hi - x.lo <= 1) x.done = true;  // no double between: the cut is hi
    }
  }
  std::vector<std::vector<double>> cuts(G, std::vector<double>(K + 1));
  for (std::size_t g = 0; g < G; ++g) {
    cuts[g].front() = 0.0;
    cuts[g].back() = 1.0;
    for (std::size_t k = 1; k < K; ++k) cuts[g][k] = std::bit_cast<double>(q[g * (K - 1) + k - 1].hi);
    for (std::size_t k = 1; k <= K; ++k) cuts[g][k] = std::max(cuts[g][k], cuts[g][k - 1]);  // a guard: they are monotone
  }
  return cuts;
}

int slot_of(const std::vector<double>& cuts, double s) {
  const auto it = std::upper_bound(cuts.begin() + 1, cuts.end() - 1, s);
  return static_cast<int>(it - (cuts.begin() + 1));
}

// Distance from s to [lo, hi) on the unit circle.
double circle_distance(double s, double lo, double hi) {
  if (s >= lo && s < hi) return 0.0;
  const double below = lo - s, above = s - hi;
  const auto wrap = [](double d) { return d - std::floor(d); };  // into [0, 1)
  return std::min(wrap(below), wrap(above));
}

}  // namespace

Decomposition Decomposition::balanced(ProcessorGrid grid, const std::vector<double>& sx, const std::vector<double>& sy,
                                      const std::vector<double>& sz, const SumOverRanks& sum) {
  Decomposition d;
  d.grid_ = grid;
  const auto sorted = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  d.x_cuts_ = quantile_cuts({sorted(sx)}, grid.nx, sum).front();
  // y within each x slab, z within each (x, y) column; one bisection for all slabs (columns).
  std::vector<std::vector<double>> slab_y(static_cast<std::size_t>(grid.nx));
  std::vector<int> slab(sx.size());
  for (std::size_t k = 0; k < sx.size(); ++k) {
    slab[k] = slot_of(d.x_cuts_, sx[k]);
    slab_y[static_cast<std::size_t>(slab[k])].push_back(sy[k]);
  }
  for (auto& v : slab_y) std::sort(v.begin(), v.end());
  d.y_cuts_ = quantile_cuts(slab_y, grid.ny, sum);
  std::vector<std::vector<double>> column_z(static_cast<std::size_t>(grid.nx * grid.ny));
  for (std::size_t k = 0; k < sx.size(); ++k) {
    const int iy = slot_of(d.y_cuts_[static_cast<std::size_t>(slab[k])], sy[k]);
    column_z[static_cast<std::size_t>(slab[k] * grid.ny + iy)].push_back(sz[k]);
  }
  for (auto& v : column_z) std::sort(v.begin(), v.end());
  d.z_cuts_ = quantile_cuts(column_z, grid.nz, sum);
  return d;
}

Decomposition Decomposition::balanced(ProcessorGrid grid, const std::vector<double>& sx, const std::vector<double>& sy,
                                      const std::vector<double>& sz) {
  return balanced(grid, sx, sy, sz, [](const std::vector<std::int64_t>& mine) { return mine; });
}

int Decomposition::owner(double sx, double sy, double sz) const {
  const int ix = slot_of(x_cuts_, sx);
  const int iy = slot_of(y_cuts_[static_cast<std::size_t>(ix)], sy);
  const int iz = slot_of(z_cuts_[static_cast<std::size_t>(ix * grid_.ny + iy)], sz);
  return (ix * grid_.ny + iy) * grid_.nz + iz;
}

std::array<double, 6> Decomposition::brick(int r) const {
  const int iz = r % grid_.nz, iy = (r / grid_.nz) % grid_.ny, ix = r / (grid_.nz * grid_.ny);
  const auto& yc = y_cuts_[static_cast<std::size_t>(ix)];
  const auto& zc = z_cuts_[static_cast<std::size_t>(ix * grid_.ny + iy)];
  return {x_cuts_[static_cast<std::size_t>(ix)], yc[static_cast<std::size_t>(iy)], zc[static_cast<std::size_t>(iz)],
          x_cuts_[static_cast<std::size_t>(ix + 1)], yc[static_cast<std::size_t>(iy + 1)], zc[static_cast<std::size_t>(iz + 1)]};
}

double Decomposition::distance2(int r, double sx, double sy, double sz, double L) const {
  const auto b = brick(r);
  const double dx = circle_distance(sx, b[0], b[3]) * L, dy = circle_distance(sy, b[1], b[4]) * L,
               dz = circle_distance(sz, b[2], b[5]) * L;
  return dx * dx + dy * dy + dz * dz;
}

double imbalance(const std::vector<long long>& per_rank) {
  if (per_rank.empty()) return 1.0;
  const double mean = static_cast<double>(std::accumulate(per_rank.begin(), per_rank.end(), 0LL)) / static_cast<double>(per_rank.size());
  const double most = static_cast<double>(*std::max_element(per_rank.begin(), per_rank.end()));
  return mean > 0 ? most / mean : 1.0;
}

}  // namespace dustdem
