#pragma once
// How much of each parallel loop each thread takes: a contiguous share per thread, in thread
// order, sized to the thread's measured speed. Cores of one machine need not be equal: on
// this project's 2-vCPU VM one core ran the engine 20-25 % slower than the other for hours
// (bench/RESULTS.md, session 11), so equal halves left the fast core waiting at every
// barrier; hybrid desktop CPUs have the same trait by design.
//
// Scheduling state only. No result depends on the shares: the sums are taken block by block
// in block order (Domain::sum_blocks), the other loops write disjoint items, and a thread's
// items stay contiguous in thread order (what the ordered candidate lists rely on).
// The shares follow the speeds only if each thread stays on its core: OMP_PROC_BIND=true
// (README). Unbound threads that swap cores keep the shares near equal, as before.
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace dustdem {

class ThreadShares {
 public:
  // Re-weighed from the busy times of this many calls of rebalance() (steps).
  static constexpr int kInterval = 32;
  // No thread's share leaves [kFloor, 2 − kFloor] / threads, whatever the clocks say.
  static constexpr double kFloor = 0.5;

  // Thread tid's items [begin, end) of n, inside a parallel region of nt threads. Thread
  // order: thread 0 the first items.
  std::pair<std::int64_t, std::int64_t> range(std::int64_t n, int tid, int nt) const {
    if (nt <= 1) return {0, n};
    if (static_cast<int>(cut_.size()) != nt + 1) return {n * tid / nt, n * (tid + 1) / nt};  // not yet sized: equal
    const auto at = [n](double f) { return std::clamp<std::int64_t>(static_cast<std::int64_t>(f * static_cast<double>(n) + 0.5), 0, n); };
    return {at(cut_[static_cast<std::size_t>(tid)]), at(cut_[static_cast<std::size_t>(tid) + 1])};
  }

  // Seconds thread tid spent on its items (inside a parallel region of nt threads; thread-safe:
  // each thread has its own padded slot).
  void add_busy(int tid, int nt, double seconds) {
    if (nt <= 1 || tid >= kMaxThreads) return;
    busy_[static_cast<std::size_t>(tid)].seconds += seconds;
  }

  // Once a step, outside parallel regions: every kInterval steps, each thread's speed (share
  // per busy second) sets its new share, halfway from the old one so a noisy interval moves
  // little. `threads` is the team size the loops use.
  void rebalance(int threads) {
    if (threads <= 1 || threads > kMaxThreads) return;
    if (static_cast<int>(cut_.size()) != threads + 1) reset(threads);
    if (fixed_ || ++calls_ < kInterval) return;
    calls_ = 0;
    std::vector<double> speed(static_cast<std::size_t>(threads));
    double total = 0;
    bool all_busy = true;
    for (std::size_t t = 0; t < speed.size(); ++t) {
      const double busy = busy_[t].seconds;
      busy_[t].seconds = 0;
      all_busy = all_busy && busy > 0;
      speed[t] = (cut_[t + 1] - cut_[t]) / busy;
      total += speed[t];
    }
    if (!all_busy || !(total < std::numeric_limits<double>::infinity())) return;  // a thread had no work: nothing to learn
    const double lo = kFloor / threads, hi = (2.0 - kFloor) / threads;
    std::vector<double> share(speed.size());
    double sum = 0;
    for (std::size_t t = 0; t < speed.size(); ++t) {
      share[t] = std::clamp(0.5 * (cut_[t + 1] - cut_[t]) + 0.5 * speed[t] / total, lo, hi);
      sum += share[t];
    }
    for (std::size_t t = 0; t < share.size(); ++t) cut_[t + 1] = cut_[t] + share[t] / sum;
    cut_.back() = 1.0;
  }

  // The current shares (fractions of the items, in thread order; empty before the first
  // parallel step): for the bench report and the tests.
  std::vector<double> shares() const {
    std::vector<double> s;
    for (std::size_t t = 0; t + 1 < cut_.size(); ++t) s.push_back(cut_[t + 1] - cut_[t]);
    return s;
  }
  // Fixes the shares (for s.size() threads; rebalance() then keeps them): the tests' lopsided
  // splits, which must give the same numbers as any other.
  void fix_shares(const std::vector<double>& s) {
    reset(static_cast<int>(s.size()));
    fixed_ = true;
    double sum = 0;
    for (double x : s) sum += x;
    for (std::size_t t = 0; t < s.size(); ++t) cut_[t + 1] = cut_[t] + s[t] / sum;
    cut_.back() = 1.0;
  }

 private:
  static constexpr int kMaxThreads = 64;
  void reset(int threads) {
    cut_.assign(static_cast<std::size_t>(threads) + 1, 0.0);
    for (int t = 0; t <= threads; ++t) cut_[static_cast<std::size_t>(t)] = static_cast<double>(t) / threads;
    for (auto& b : busy_) b.seconds = 0;
    calls_ = 0;
    fixed_ = false;
  }
  struct alignas(64) Busy {  // one cache line per thread: no false sharing
    double seconds = 0;
  };
  std::vector<double> cut_;  // thread t takes the items [cut_[t], cut_[t+1]) n
  std::vector<Busy> busy_ = std::vector<Busy>(kMaxThreads);
  int calls_ = 0;
  bool fixed_ = false;
};

}  // namespace dustdem
