#pragma once
// Where the particles are and who sums what: the periodic box and its current edge, the
// minimum image, the neighbour search and the global (deterministic) reductions. One process
// today; an MPI decomposition replaces this object without the physics learning of it.
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "space/neighbour_search.hpp"
#include "space/periodic_box.hpp"
#include "state/particles.hpp"

namespace dustdem {

class Domain {
 public:
  // Fixed-size blocks for deterministic reductions: each block is summed in order by one
  // thread, then the blocks in order, so sums do not depend on the thread count.
  static constexpr std::int64_t kBlock = 256;

  Domain() = default;
  Domain(PeriodicBox box, double L, std::int64_t parallel_min) : box_(box), parallel_min_(parallel_min) { set_length(L); }

  const PeriodicBox& box() const { return box_; }
  double length() const { return L_; }
  void set_length(double L) { L_ = L; inv_L_ = 1.0 / L; }
  // Loops over fewer items run on one thread (waking threads costs more than it saves).
  bool parallel(std::int64_t items) const { return items > parallel_min_; }
  std::int64_t parallel_min() const { return parallel_min_; }

  // The box edge and its inverse as a value, for minimum_image in hot loops (a local copy
  // stays in registers; a member read through the Domain would be reloaded after each store).
  struct ImageRule {
    double L, inv_L;
  };
  ImageRule image_rule() const { return {L_, inv_L_}; }
  // Pair vector and image shift of a − b (MODEL §6.4).
  MinimumImage image(const Particles& p, std::int32_t a, std::int32_t b) const {
    return minimum_image({p.x[a] - p.x[b], p.y[a] - p.y[b], p.z[a] - p.z[b]}, L_, inv_L_);
  }
  Vec3 separation(const Particles& p, std::int32_t a, std::int32_t b) const { return image(p, a, b).r; }

  std::vector<CandidatePair> candidate_pairs(const Particles& p, double cutoff) { return search_.candidate_pairs(p, L_, cutoff); }
  std::vector<std::int64_t> morton_order(const Particles& p, double cutoff) { return search_.morton_order(p, L_, cutoff); }
  void particles_permuted() { search_.particles_permuted(); }

  // Σ over [0, n) in fixed blocks: block(begin, end) returns one block's Sums, which are added
  // to `init` in block order (Sums::operator+=). Independent of the thread count. Blocks
  // hold kBlock items, the last one the remainder too (kBlock to 2 kBlock − 1 items): only a
  // lone block of n < kBlock items is shorter (the vector contact pass relies on it).
  template <class Sums, class BlockFn>
  Sums sum_blocks(std::int64_t n, Sums init, BlockFn&& block) const {
    const std::int64_t blocks = n <= 0 ? 0 : std::max<std::int64_t>(1, n / kBlock);
    std::vector<Sums> partial(static_cast<std::size_t>(blocks));
#pragma omp parallel for schedule(static) if (blocks > parallel_min_ / kBlock)
    for (std::int64_t blk = 0; blk < blocks; ++blk)
      partial[static_cast<std::size_t>(blk)] = block(blk * kBlock, blk + 1 == blocks ? n : (blk + 1) * kBlock);
    for (const Sums& s : partial) init += s;
    return init;
  }

 private:
  PeriodicBox box_;
  double L_ = 0, inv_L_ = 0;
  std::int64_t parallel_min_ = 2048;
  NeighbourSearch search_;
};

}  // namespace dustdem
