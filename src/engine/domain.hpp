#pragma once
// Where the particles are and who sums what: the periodic box and its current edge, the
// minimum image, the neighbour search and the global (deterministic) reductions. One process
// today; an MPI decomposition replaces this object without the physics learning of it.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "space/neighbour_search.hpp"
#include "space/periodic_box.hpp"
#include "state/particles.hpp"

namespace dustdem {

// A split of one loop's blocks between the threads, sized to how fast each thread got through
// its part in the last steps (bench/RESULTS.md, session 19). Per loop: the halves of different
// loops are uneven in different directions (session 18). Results do not depend on it: each block
// is summed by one thread, and the blocks in order.
class ThreadSplit {
 public:
  // Boundaries for T threads over `blocks` blocks: thread t takes [bound(t), bound(t + 1)).
  void prepare(int threads, std::int64_t blocks) {
    if (static_cast<int>(share_.size()) != threads) share_.assign(static_cast<std::size_t>(threads), 1.0 / threads);
    seconds_.assign(static_cast<std::size_t>(threads), 0.0);
    bounds_.assign(static_cast<std::size_t>(threads) + 1, 0);
    double cum = 0;
    for (int t = 0; t < threads; ++t) {
      cum += share_[static_cast<std::size_t>(t)];
      bounds_[static_cast<std::size_t>(t) + 1] = t + 1 == threads ? blocks : std::min<std::int64_t>(blocks, std::llround(cum * static_cast<double>(blocks)));
    }
  }
  std::int64_t bound(int t) const { return bounds_[static_cast<std::size_t>(t)]; }
  void record(int t, double seconds) { seconds_[static_cast<std::size_t>(t)] = seconds; }
  // The next shares: each timed thread's blocks per second, smoothed. A thread that had no
  // block (or no time) keeps its share; the timed ones divide theirs by speed. Each share is
  // floored at 0.1/T before the shares are renormalized.
  void update() {
    const std::size_t T = share_.size();
    speed_.assign(T, 0.0);
    double total_speed = 0, timed_share = 0;
    std::size_t timed = 0;
    for (std::size_t t = 0; t < T; ++t) {
      const auto items = static_cast<double>(bounds_[t + 1] - bounds_[t]);
      if (!(seconds_[t] > 0) || items <= 0) continue;
      speed_[t] = items / seconds_[t];
      total_speed += speed_[t];
      timed_share += share_[t];
      ++timed;
    }
    if (timed < 2) return;  // nothing to compare
    for (std::size_t t = 0; t < T; ++t)
      if (speed_[t] > 0)
        share_[t] = std::max(0.1 / static_cast<double>(T), (1 - kRate) * share_[t] + kRate * timed_share * speed_[t] / total_speed);
    double sum = 0;
    for (const double x : share_) sum += x;
    for (double& x : share_) x /= sum;
  }

 private:
  static constexpr double kRate = 0.2;
  std::vector<double> share_, seconds_, speed_;
  std::vector<std::int64_t> bounds_;
};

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
  // With a ThreadSplit, the threads take its shares of the blocks instead of equal ones.
  template <class Sums, class BlockFn>
  Sums sum_blocks(std::int64_t n, Sums init, BlockFn&& block, ThreadSplit* split = nullptr) const {
    const std::int64_t blocks = n <= 0 ? 0 : std::max<std::int64_t>(1, n / kBlock);
    std::vector<Sums> partial(static_cast<std::size_t>(blocks));
    const auto one = [&](std::int64_t blk) {
      partial[static_cast<std::size_t>(blk)] = block(blk * kBlock, blk + 1 == blocks ? n : (blk + 1) * kBlock);
    };
    const bool parallel = blocks > parallel_min_ / kBlock;
    const int threads = omp_get_max_threads();
    if (split && parallel && threads > 1) {
      split->prepare(threads, blocks);
#pragma omp parallel num_threads(threads)
      {
        const int t = omp_get_thread_num();
        if (omp_get_num_threads() == threads) {
          const double start = omp_get_wtime();
          for (std::int64_t blk = split->bound(t); blk < split->bound(t + 1); ++blk) one(blk);
          split->record(t, omp_get_wtime() - start);
        } else {  // fewer threads than asked for: equal shares
#pragma omp for schedule(static)
          for (std::int64_t blk = 0; blk < blocks; ++blk) one(blk);
        }
      }
      split->update();
    } else {
#pragma omp parallel for schedule(static) if (parallel)
      for (std::int64_t blk = 0; blk < blocks; ++blk) one(blk);
    }
    for (const Sums& s : partial) init += s;
    return init;
  }
  // The balanced splits of the two heaviest loops (the contact pass; the gather with the
  // second kick). Bookkeeping of speed, not state.
  ThreadSplit& contact_split() const { return contact_split_; }
  ThreadSplit& kick_split() const { return kick_split_; }

 private:
  PeriodicBox box_;
  double L_ = 0, inv_L_ = 0;
  std::int64_t parallel_min_ = 2048;
  NeighbourSearch search_;
  mutable ThreadSplit contact_split_, kick_split_;
};

}  // namespace dustdem
