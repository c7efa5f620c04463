// The cell-list neighbour search against a brute-force oracle (every pair, minimum image), and
// its order: the same list on any thread count, and the same after a Morton re-sort whose
// binning is reused (particles_permuted) as after binning afresh.
#include <doctest/doctest.h>
#include <omp.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "space/neighbour_search.hpp"
#include "space/periodic_box.hpp"

using namespace dustdem;

namespace {

Particles random_particles(std::size_t n, double L, std::uint64_t seed) {
  Particles p;
  p.resize(n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5 * L, 0.5 * L);
  for (std::size_t k = 0; k < n; ++k) {
    p.x[k] = u(rng);
    p.y[k] = u(rng);
    p.z[k] = u(rng);
    p.id[k] = static_cast<std::int64_t>((k * 7919) % n);  // ids not in storage order
  }
  return p;
}

std::set<std::pair<std::int64_t, std::int64_t>> brute_force(const Particles& p, double L, double cutoff) {
  std::set<std::pair<std::int64_t, std::int64_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 r = minimum_image({p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]}, L, 1.0 / L).r;
      if (dot(r, r) < cutoff * cutoff) out.insert({p.id[i], p.id[j]});
    }
  return out;
}

std::set<std::pair<std::int64_t, std::int64_t>> as_id_set(const Particles& p, const std::vector<CandidatePair>& pairs) {
  std::set<std::pair<std::int64_t, std::int64_t>> out;
  for (const auto& pr : pairs) {
    CHECK(pr.a < pr.b);
    out.insert(std::minmax(p.id[pr.a], p.id[pr.b]));
  }
  CHECK(out.size() == pairs.size());  // no pair twice
  return out;
}

}  // namespace

TEST_CASE("candidate pairs equal the brute-force pairs, on 3 cells and on many") {
  for (const double cells : {3.2, 11.7}) {
    const double cutoff = 1.0, L = cells * cutoff;
    const Particles p = random_particles(600, L, 3);
    NeighbourSearch search;
    const auto pairs = search.candidate_pairs(p, L, cutoff);
    INFO("box of " << cells << " cutoffs");
    CHECK(as_id_set(p, pairs) == [&] {
      auto ref = brute_force(p, L, cutoff);
      std::set<std::pair<std::int64_t, std::int64_t>> ids;
      for (auto pr : ref) ids.insert(std::minmax(pr.first, pr.second));
      return ids;
    }());
    CHECK(!pairs.empty());
  }
}

TEST_CASE("candidate pairs come in the same order on 1 and 2 threads, and after a reused binning") {
  const double cutoff = 1.0, L = 17.3;
  Particles p = random_particles(5000, L, 11);
  NeighbourSearch one, two;
  omp_set_num_threads(1);
  const auto serial = one.candidate_pairs(p, L, cutoff);
  omp_set_num_threads(2);
  const auto parallel = two.candidate_pairs(p, L, cutoff);
  REQUIRE(serial.size() == parallel.size());
  CHECK(std::equal(serial.begin(), serial.end(), parallel.begin(), [](auto u, auto v) { return u.a == v.a && u.b == v.b; }));

  // Re-sort, then compare the reused binning with a fresh one.
  NeighbourSearch reuse, fresh;
  const auto order = reuse.morton_order(p, L, cutoff);
  p.permute(order);
  reuse.particles_permuted();
  const auto a = reuse.candidate_pairs(p, L, cutoff);
  const auto b = fresh.candidate_pairs(p, L, cutoff);
  REQUIRE(a.size() == b.size());
  CHECK(std::equal(a.begin(), a.end(), b.begin(), [](auto u, auto v) { return u.a == v.a && u.b == v.b; }));
  CHECK(as_id_set(p, a).size() == serial.size());
}
