#include "space/neighbour_search.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "space/morton.hpp"
#include "space/periodic_box.hpp"

namespace dustdem {

namespace {
std::uint32_t cell_coord(double x, double L, int n) {
  // x ∈ [−L/2, L/2) → [0, n); clamp guards the last ulp.
  const int c = static_cast<int>(std::floor((x / L + 0.5) * n));
  return static_cast<std::uint32_t>(std::clamp(c, 0, n - 1));
}
std::uint32_t morton_component(std::uint64_t key, int axis) {
  std::uint32_t v = 0;
  for (int bit = 0; bit < 21; ++bit) v |= static_cast<std::uint32_t>((key >> (3 * bit + axis)) & 1u) << bit;
  return v;
}
}  // namespace

void NeighbourSearch::bin(const Particles& p, double L, double cutoff) {
  n_cells_ = static_cast<int>(std::floor(L / cutoff));
  if (n_cells_ < 3)
    throw std::invalid_argument(fmt::format("box edge {:.4g} m holds fewer than 3 neighbour cells of {:.4g} m", L, cutoff));
  if (L / cutoff > (1 << 20))
    throw std::invalid_argument(fmt::format("box edge {:.4g} m is more than 2^20 neighbour cells wide", L));
  const std::size_t n = p.size();
  cell_key_.resize(n);
  struct Entry {
    std::uint64_t key;
    std::int64_t id, index;
  };
  std::vector<Entry> entries(n);  // sorted by value: no indirection in the comparisons
  for (std::size_t k = 0; k < n; ++k) {
    cell_key_[k] = morton_key(cell_coord(p.x[k], L, n_cells_), cell_coord(p.y[k], L, n_cells_), cell_coord(p.z[k], L, n_cells_));
    entries[k] = {cell_key_[k], p.id[k], static_cast<std::int64_t>(k)};
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& u, const Entry& v) { return u.key != v.key ? u.key < v.key : u.id < v.id; });
  sorted_.resize(n);
  for (std::size_t k = 0; k < n; ++k) sorted_[k] = entries[k].index;
  run_key_.clear();
  run_start_.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (k == 0 || entries[k].key != entries[k - 1].key) {
      run_key_.push_back(entries[k].key);
      run_start_.push_back(static_cast<std::int64_t>(k));
    }
  run_start_.push_back(static_cast<std::int64_t>(n));
  binned_L_ = L;
  binned_cutoff_ = cutoff;
  binned_ = true;
}

void NeighbourSearch::particles_permuted() {
  // Particle k is now the one that was sorted_[k]: the cells and runs are unchanged, the
  // sorted order becomes the identity.
  std::vector<std::uint64_t> key(cell_key_.size());
  for (std::size_t k = 0; k < key.size(); ++k) key[k] = cell_key_[static_cast<std::size_t>(sorted_[k])];
  cell_key_ = std::move(key);
  for (std::size_t k = 0; k < sorted_.size(); ++k) sorted_[k] = static_cast<std::int64_t>(k);
  binned_ = true;
}

std::vector<std::int64_t> NeighbourSearch::morton_order(const Particles& p, double L, double cutoff) {
  bin(p, L, cutoff);
  binned_ = false;  // valid again only once the caller says it permuted the particles
  return sorted_;
}

std::vector<CandidatePair> NeighbourSearch::candidate_pairs(const Particles& p, double L, double cutoff) {
  // The binning of morton_order serves if nothing but the permutation happened since.
  if (!(binned_ && binned_L_ == L && binned_cutoff_ == cutoff && cell_key_.size() == p.size())) bin(p, L, cutoff);
  binned_ = false;
  const double inv_L = 1.0 / L, cut2 = cutoff * cutoff;
  const int nc = n_cells_;
  std::vector<std::vector<CandidatePair>> per_thread(static_cast<std::size_t>(omp_get_max_threads()));
  const auto runs = static_cast<std::int64_t>(run_key_.size());
  const double* __restrict px = p.x.data();
  const double* __restrict py = p.y.data();
  const double* __restrict pz = p.z.data();
#pragma omp parallel
  {
    auto& mine = per_thread[static_cast<std::size_t>(omp_get_thread_num())];
    const auto test = [&](std::int64_t i, std::int64_t j) {
      const Vec3 rij = minimum_image({px[i] - px[j], py[i] - py[j], pz[i] - pz[j]}, L, inv_L).r;
      if (dot(rij, rij) < cut2) mine.push_back({static_cast<std::int32_t>(std::min(i, j)), static_cast<std::int32_t>(std::max(i, j))});
    };
    // Cell by cell, over a half shell: the cell's own pairs, then the 13 neighbour cells whose
    // offset (dx, dy, dz) is lexicographically positive. With ≥ 3 cells per edge the opposite
    // offset is a different cell, so every pair of cells is visited once; the neighbour runs
    // are looked up once per occupied cell, not once per particle.
#pragma omp for schedule(static)
    for (std::int64_t r = 0; r < runs; ++r) {
      const std::uint64_t key = run_key_[r];
      const int cx = static_cast<int>(morton_component(key, 0)), cy = static_cast<int>(morton_component(key, 1)),
                cz = static_cast<int>(morton_component(key, 2));
      std::int64_t neighbour_runs[13];
      int found = 0;
      for (int dx = 0; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            if (dx == 0 && (dy < 0 || (dy == 0 && dz <= 0))) continue;  // the other half, and the cell itself
            const auto wrap = [nc](int c) { return static_cast<std::uint32_t>((c + nc) % nc); };
            const std::uint64_t nk = morton_key(wrap(cx + dx), wrap(cy + dy), wrap(cz + dz));
            const auto it = std::lower_bound(run_key_.begin(), run_key_.end(), nk);
            if (it != run_key_.end() && *it == nk) neighbour_runs[found++] = it - run_key_.begin();
          }
      for (std::int64_t si = run_start_[r]; si < run_start_[r + 1]; ++si) {
        const std::int64_t i = sorted_[si];
        for (std::int64_t sj = si + 1; sj < run_start_[r + 1]; ++sj) test(i, sorted_[sj]);
        for (int q = 0; q < found; ++q)
          for (std::int64_t sj = run_start_[neighbour_runs[q]]; sj < run_start_[neighbour_runs[q] + 1]; ++sj) test(i, sorted_[sj]);
      }
    }
  }
  // A static schedule gives thread t the t-th contiguous chunk of runs, so the threads' lists
  // in thread order are the serial list: the same order on any thread count, without a sort.
  std::vector<CandidatePair> all;
  for (auto& v : per_thread) all.insert(all.end(), v.begin(), v.end());
  return all;
}

}  // namespace dustdem
