#include "parallel/decomposition.hpp"

#include <algorithm>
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

// n parts of `values` at their quantiles: cuts[0] = 0, cuts[n] = 1, cut k midway between the
// neighbouring order statistics (equal parts where there are no particles).
std::vector<double> quantile_cuts(std::vector<double> values, int n) {
  std::vector<double> cuts(static_cast<std::size_t>(n) + 1);
  cuts.front() = 0.0;
  cuts.back() = 1.0;
  std::sort(values.begin(), values.end());
  const auto m = static_cast<std::int64_t>(values.size());
  for (int k = 1; k < n; ++k) {
    if (m < 2) { cuts[static_cast<std::size_t>(k)] = static_cast<double>(k) / n; continue; }
    const std::int64_t i = std::clamp<std::int64_t>(k * m / n, 1, m - 1);
    cuts[static_cast<std::size_t>(k)] = 0.5 * (values[static_cast<std::size_t>(i - 1)] + values[static_cast<std::size_t>(i)]);
  }
  for (int k = 1; k <= n; ++k)  // monotone, even for repeated values
    cuts[static_cast<std::size_t>(k)] = std::max(cuts[static_cast<std::size_t>(k)], cuts[static_cast<std::size_t>(k - 1)]);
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
                                      const std::vector<double>& sz) {
  Decomposition d;
  d.grid_ = grid;
  d.x_cuts_ = quantile_cuts(sx, grid.nx);
  std::vector<std::vector<std::size_t>> slab(static_cast<std::size_t>(grid.nx));
  for (std::size_t k = 0; k < sx.size(); ++k) slab[static_cast<std::size_t>(slot_of(d.x_cuts_, sx[k]))].push_back(k);
  d.y_cuts_.resize(static_cast<std::size_t>(grid.nx));
  d.z_cuts_.resize(static_cast<std::size_t>(grid.nx * grid.ny));
  for (int ix = 0; ix < grid.nx; ++ix) {
    const auto& members = slab[static_cast<std::size_t>(ix)];
    std::vector<double> y;
    for (auto k : members) y.push_back(sy[k]);
    d.y_cuts_[static_cast<std::size_t>(ix)] = quantile_cuts(y, grid.ny);
    std::vector<std::vector<double>> column(static_cast<std::size_t>(grid.ny));
    for (auto k : members) column[static_cast<std::size_t>(slot_of(d.y_cuts_[static_cast<std::size_t>(ix)], sy[k]))].push_back(sz[k]);
    for (int iy = 0; iy < grid.ny; ++iy)
      d.z_cuts_[static_cast<std::size_t>(ix * grid.ny + iy)] = quantile_cuts(column[static_cast<std::size_t>(iy)], grid.nz);
  }
  return d;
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
