// The gather index against a brute-force oracle: after random creations and removals of
// contacts (followed from the ContactMap's change log, not rebuilt), every particle's force
// and torque — gathered from the slots' end records — equal, bit for bit, the sum of the slot
// fields over its contacts taken in the order of the partners' ids; and the index rebuilt from
// scratch gives the same bits, as does a removal between the pass and the gather. Sizes: 40 particles
// (with AVX-512, all of them through the 8-lane gather), 43 (the last 3 through the scalar
// loop after it), and 525 on 2 threads (two blocks of the gather, the second with a tail). A
// build without AVX-512 runs the scalar loop alone. The 8-lane gather reads its records by
// index with intrinsic loads; this oracle, not only AddressSanitizer, guards their bounds.
#include <doctest/doctest.h>
#include <omp.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "engine/contact_force_pass.hpp"

using namespace dustdem;

namespace {

struct Network {
  std::size_t n_particles;
  Particles p;
  ContactMap c;
  SlotOutputs out;
  std::mt19937_64 rng{17};
  std::uniform_real_distribution<double> u{-1.0, 1.0};

  explicit Network(std::size_t n) : n_particles(n) {
    p.resize(n_particles);
    for (std::size_t k = 0; k < n_particles; ++k) p.id[k] = static_cast<std::int64_t>((k * 13) % n_particles);  // ids not in storage order
  }
  void connect(std::int32_t i, std::int32_t j) {
    if (p.id[i] > p.id[j]) std::swap(i, j);
    if (i == j || c.find(pair_key(p.id[i], p.id[j])) >= 0) return;
    c.insert(pair_key(p.id[i], p.id[j]), i, j, {}, {}, 0.0, {});
    out.resize(c.size());  // fresh values for every slot below
  }
  void disconnect(std::size_t s) {
    c.erase(s);
    out.erase(s);
  }
  // Random per-slot results, and the end records the gather reads written from them as the force
  // pass writes them (SlotOutputs::store_ends); the oracle sums the fields.
  void fill_outputs() {
    for (const auto& f : kSlotOutputFields)
      for (double& v : out.*f.member) v = u(rng) * std::ldexp(1.0, static_cast<int>(rng() % 40) - 20);  // wide range: order matters
    for (std::size_t s = 0; s < c.size(); ++s)
      out.store_ends(s, {out.fx[s], out.fy[s], out.fz[s]}, {out.tax[s], out.tay[s], out.taz[s]}, {out.tbx[s], out.tby[s], out.tbz[s]});
  }
};

// F and T of particle k summed over its contacts in partner-id order, by brute force.
std::vector<double> oracle(const Network& w) {
  const std::size_t n_particles = w.n_particles;
  std::vector<double> ft(6 * n_particles, 0.0);
  for (std::size_t k = 0; k < n_particles; ++k) {
    std::vector<std::pair<std::int64_t, std::size_t>> mine;  // (partner id, 2 slot + side)
    for (std::size_t s = 0; s < w.c.size(); ++s) {
      if (static_cast<std::size_t>(w.c.a[s]) == k) mine.push_back({w.p.id[w.c.b[s]], 2 * s});
      if (static_cast<std::size_t>(w.c.b[s]) == k) mine.push_back({w.p.id[w.c.a[s]], 2 * s + 1});
    }
    std::sort(mine.begin(), mine.end());
    double f[6] = {0, 0, 0, 0, 0, 0};
    for (const auto& [partner, e] : mine) {
      const std::size_t s = e / 2;
      const double sign = (e & 1) ? -1.0 : 1.0;
      f[0] += sign * w.out.fx[s];
      f[1] += sign * w.out.fy[s];
      f[2] += sign * w.out.fz[s];
      f[3] += (e & 1) ? w.out.tbx[s] : w.out.tax[s];
      f[4] += (e & 1) ? w.out.tby[s] : w.out.tay[s];
      f[5] += (e & 1) ? w.out.tbz[s] : w.out.taz[s];
    }
    for (int q = 0; q < 6; ++q) ft[6 * k + static_cast<std::size_t>(q)] = f[q];
  }
  return ft;
}

// The gathered F and T.
std::vector<double> gathered(GatherIndex& index, Network& w, const Domain& dom) {
  const std::size_t n_particles = w.n_particles;
  index.sync(w.c, n_particles);
  index.gather(w.p, w.out, dom);
  std::vector<double> ft(6 * n_particles);
  for (std::size_t k = 0; k < n_particles; ++k) {
    ft[6 * k + 0] = w.p.fx[k]; ft[6 * k + 1] = w.p.fy[k]; ft[6 * k + 2] = w.p.fz[k];
    ft[6 * k + 3] = w.p.tx[k]; ft[6 * k + 4] = w.p.ty[k]; ft[6 * k + 5] = w.p.tz[k];
  }
  return ft;
}

// Random creations and removals on n particles, the followed index checked every 10 of them,
// the gather on `threads` threads (parallel from 16 particles).
void follow_and_check(std::size_t n, int threads) {
  CAPTURE(n);
  CAPTURE(threads);
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(threads);
  const Domain dom(PeriodicBox{1.0, 1e-5, 1.0}, 1.0, 16);
  Network w(n);
  GatherIndex followed;
  std::size_t checks = 0, max_row = 0;
  for (int round = 0; round < 300; ++round) {
    for (int op = 0; op < 10; ++op) {
      // Mostly creations early on, so some particles collect more contacts than a row holds.
      if (w.c.size() < 10 || w.rng() % 100 < (round < 100 ? 80u : 52u))
        w.connect(static_cast<std::int32_t>(w.rng() % (round < 50 ? 6 : n)), static_cast<std::int32_t>(w.rng() % n));
      else
        w.disconnect(w.rng() % w.c.size());
    }
    w.fill_outputs();
    const auto expect = oracle(w);
    CHECK(gathered(followed, w, dom) == expect);
    ContactMap copy = w.c;  // a fresh index over the same map: a rebuild
    copy.rehash();
    GatherIndex fresh;
    Network same = w;
    same.c = copy;
    CHECK(gathered(fresh, same, dom) == expect);
    // A removal after the pass, as of a broken contact: the last slot's end records move with
    // its fields (SlotOutputs::erase), so the gather still matches the oracle without a refill.
    if (w.c.size() > 1) {
      w.disconnect(w.rng() % (w.c.size() - 1));
      CHECK(gathered(followed, w, dom) == oracle(w));
    }
    ++checks;
    std::vector<std::size_t> row(n, 0);
    for (std::size_t s = 0; s < w.c.size(); ++s) { ++row[w.c.a[s]]; ++row[w.c.b[s]]; }
    max_row = std::max(max_row, *std::max_element(row.begin(), row.end()));
  }
  MESSAGE("checks " << checks << ", contacts " << w.c.size() << ", most contacts of one particle " << max_row
                    << ", rebuilds of the followed index " << followed.rebuilds());
  CHECK(max_row > 8);                  // rows had to grow
  CHECK(followed.rebuilds() < 10);     // the log was followed, not rebuilt every round
  omp_set_num_threads(threads_before);
}

}  // namespace

TEST_CASE("gather index: followed through 3000 creations and removals, bitwise equal to the oracle and to a rebuild") {
  follow_and_check(40, 1);
  follow_and_check(43, 1);
  follow_and_check(2 * 256 + 13, 2);
}
