// The brick decomposition as pure functions (no MPI needed): the processor grid for any rank
// count, quantile cuts that balance a clustered (fractal-like) particle set, owners and the
// periodic distance to a brick against brute force, and the cuts found from points spread
// over ranks (threads standing in for them) against the cuts from all points in one place.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <barrier>
#include <random>
#include <thread>
#include <tuple>
#include <vector>

#include "parallel/decomposition.hpp"

using namespace dustdem;

TEST_CASE("processor grid: nx ny nz = R, the most cubic, nx >= ny >= nz") {
  const auto g = [](int r) { const auto p = processor_grid(r); return std::vector<int>{p.nx, p.ny, p.nz}; };
  CHECK(g(1) == std::vector<int>{1, 1, 1});
  CHECK(g(2) == std::vector<int>{2, 1, 1});
  CHECK(g(3) == std::vector<int>{3, 1, 1});
  CHECK(g(4) == std::vector<int>{2, 2, 1});
  CHECK(g(8) == std::vector<int>{2, 2, 2});
  CHECK(g(12) == std::vector<int>{3, 2, 2});
  CHECK(g(7) == std::vector<int>{7, 1, 1});
  CHECK(g(64) == std::vector<int>{4, 4, 4});
  for (int r = 1; r <= 100; ++r) {
    const auto p = processor_grid(r);
    CHECK(p.size() == r);
    CHECK((p.nx >= p.ny && p.ny >= p.nz));
  }
  CHECK_THROWS(processor_grid(0));
}

TEST_CASE("quantile cuts balance a clustered set; owner and distance agree with brute force") {
  // Particles on a few small clumps in a mostly empty box (as an aggregate at the start).
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> clump(0, 0.02);
  std::vector<double> sx, sy, sz;
  for (int c = 0; c < 5; ++c) {
    const double cx = u(rng), cy = u(rng), cz = u(rng);
    for (int k = 0; k < 2000; ++k) {
      const auto wrap = [](double s) { return s - std::floor(s); };
      sx.push_back(wrap(cx + clump(rng)));
      sy.push_back(wrap(cy + clump(rng)));
      sz.push_back(wrap(cz + clump(rng)));
    }
  }
  for (int ranks : {2, 3, 4, 6, 8, 12}) {
    const Decomposition d = Decomposition::balanced(processor_grid(ranks), sx, sy, sz);
    std::vector<long long> count(static_cast<std::size_t>(ranks), 0);
    for (std::size_t k = 0; k < sx.size(); ++k) {
      const int r = d.owner(sx[k], sy[k], sz[k]);
      REQUIRE((r >= 0 && r < ranks));
      ++count[static_cast<std::size_t>(r)];
      const auto b = d.brick(r);  // the owner's brick holds the point
      CHECK((sx[k] >= b[0] && sx[k] < b[3] && sy[k] >= b[1] && sy[k] < b[4] && sz[k] >= b[2] && sz[k] < b[5]));
      CHECK(d.distance2(r, sx[k], sy[k], sz[k], 1.0) == 0.0);
    }
    INFO("ranks " << ranks);
    CHECK(imbalance(count) < 1.01);  // equal bricks would leave most of them empty
    // Periodic distance to every brick against brute force over the 27 images of the point.
    for (int trial = 0; trial < 200; ++trial) {
      const double px = u(rng), py = u(rng), pz = u(rng);
      for (int r = 0; r < ranks; ++r) {
        const auto b = d.brick(r);
        double best = 1e9;
        for (int ix = -1; ix <= 1; ++ix)
          for (int iy = -1; iy <= 1; ++iy)
            for (int iz = -1; iz <= 1; ++iz) {
              const auto gap = [](double s, double lo, double hi) { return s < lo ? lo - s : (s >= hi ? s - hi : 0.0); };
              const double dx = gap(px + ix, b[0], b[3]), dy = gap(py + iy, b[1], b[4]), dz = gap(pz + iz, b[2], b[5]);
              best = std::min(best, dx * dx + dy * dy + dz * dz);
            }
        CHECK(d.distance2(r, px, py, pz, 2.0) == doctest::Approx(4.0 * best).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("the cuts from points spread over ranks are the cuts from all points in one place") {
  // R ranks as R threads of this process, each holding an uneven share of the points (one
  // holds none); their sums over ranks meet at a barrier. Every rank must find bitwise the
  // cuts the one-process call finds from all points.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> clump(0, 0.03);
  std::vector<double> sx, sy, sz;
  for (int k = 0; k < 6000; ++k) {
    const auto wrap = [](double s) { return s - std::floor(s); };
    const double c = k % 3 == 0 ? 0.2 : 0.7;
    sx.push_back(wrap(c + clump(rng)));
    sy.push_back(wrap(0.5 + clump(rng)));
    sz.push_back(k % 7 == 0 ? 0.25 : wrap(c + clump(rng)));  // repeated values too
  }
  for (int ranks : {2, 3, 5, 8}) {
    const ProcessorGrid grid = processor_grid(ranks);
    const Decomposition one = Decomposition::balanced(grid, sx, sy, sz);
    std::vector<std::vector<std::int64_t>> posted(static_cast<std::size_t>(ranks));
    std::barrier meet(ranks);
    std::vector<Decomposition> found(static_cast<std::size_t>(ranks));
    std::atomic<bool> failed{false};
    std::vector<std::thread> threads;
    for (int r = 0; r < ranks; ++r)
      threads.emplace_back([&, r] {
        std::vector<double> x, y, z;  // rank r: the points k with k mod (R + 1) = r, rank 0 also R's
        for (std::size_t k = 0; k < sx.size(); ++k) {
          const auto share = static_cast<int>(k % static_cast<std::size_t>(ranks + 1));
          if (share == r || (r == 0 && share == ranks)) { x.push_back(sx[k]); y.push_back(sy[k]); z.push_back(sz[k]); }
        }
        if (r == ranks - 1) x.clear(), y.clear(), z.clear();  // a rank with no particles
        try {
          found[static_cast<std::size_t>(r)] = Decomposition::balanced(grid, x, y, z, [&](const std::vector<std::int64_t>& mine) {
            posted[static_cast<std::size_t>(r)] = mine;
            meet.arrive_and_wait();
            std::vector<std::int64_t> total(mine.size(), 0);
            for (const auto& v : posted)
              for (std::size_t j = 0; j < total.size() && j < v.size(); ++j) total[j] += v[j];
            meet.arrive_and_wait();
            return total;
          });
        } catch (...) {
          failed = true;  // reported below; the barrier goes on without this thread
          meet.arrive_and_drop();
        }
      });
    for (auto& t : threads) t.join();
    REQUIRE(!failed);
    // The points left on the ranks (the last rank's share was dropped): the one-process cuts of those.
    std::vector<double> kx, ky, kz;
    for (std::size_t k = 0; k < sx.size(); ++k)
      if (static_cast<int>(k % static_cast<std::size_t>(ranks + 1)) != ranks - 1) { kx.push_back(sx[k]); ky.push_back(sy[k]); kz.push_back(sz[k]); }
    const Decomposition kept = Decomposition::balanced(grid, kx, ky, kz);
    INFO("ranks " << ranks);
    for (int r = 0; r < ranks; ++r) CHECK(found[static_cast<std::size_t>(r)] == kept);
    CHECK(!(one == kept));  // the dropped share changes the cuts: the comparison can tell
    std::vector<long long> count(static_cast<std::size_t>(ranks), 0);
    for (std::size_t k = 0; k < kx.size(); ++k) ++count[static_cast<std::size_t>(kept.owner(kx[k], ky[k], kz[k]))];
    CHECK(imbalance(count) < 1.02);
  }
}

TEST_CASE("cuts: exact counts below each cut; ties at 0 and on a target; groups of 0 and 1 points; bounded rounds") {
  const auto count_below = [](const std::vector<double>& v, double cut) {
    return std::count_if(v.begin(), v.end(), [cut](double s) { return s < cut; });
  };
  const auto x_cuts = [](const Decomposition& d) {  // the x cuts from the bricks of the first rank of each x slab
    std::vector<double> c;
    for (int ix = 0; ix < d.grid().nx; ++ix) c.push_back(d.brick(ix * d.grid().ny * d.grid().nz)[0]);
    return c;
  };
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  // Distinct values: every x cut has exactly clamp(k m / n, 1, m − 1) below it.
  std::vector<double> sx(1001), sy(1001), sz(1001);
  for (std::size_t k = 0; k < sx.size(); ++k) { sx[k] = u(rng); sy[k] = u(rng); sz[k] = u(rng); }
  const Decomposition d7 = Decomposition::balanced(ProcessorGrid{7, 1, 1}, sx, sy, sz);
  const auto c7 = x_cuts(d7);
  for (int k = 1; k < 7; ++k) CHECK(count_below(sx, c7[static_cast<std::size_t>(k)]) == k * 1001 / 7);

  // Ties: 40 % of the points at exactly 0, 30 % at exactly 0.5, the rest above (cuts 1 and 2 fall
  // inside the two runs).
  for (std::size_t k = 0; k < sx.size(); ++k) sx[k] = k % 10 < 4 ? 0.0 : (k % 10 < 7 ? 0.5 : 0.5 + 0.5 * u(rng) + 1e-9);
  int sums = 0;
  const Decomposition d4 = Decomposition::balanced(ProcessorGrid{4, 1, 1}, sx, sy, sz, [&](const std::vector<std::int64_t>& v) {
    ++sums;
    return v;
  });
  CHECK(sums <= 1 + 100);  // the group sizes, then at most ~30 + 62 rounds (one level here: y and z have one part)
  const auto c4 = x_cuts(d4);
  const auto zeros = count_below(sx, std::nextafter(0.0, 1.0)), halves = count_below(sx, std::nextafter(0.5, 1.0));
  // Cut 1 (target 250) lies inside the zeros: just above 0, all 401 zeros below it.
  CHECK(c4[1] == std::nextafter(0.0, 1.0));
  CHECK(count_below(sx, c4[1]) == zeros);
  // Cut 2 (target 500) inside the run at 0.5: just above it, all of them below.
  CHECK(c4[2] == std::nextafter(0.5, 1.0));
  CHECK(count_below(sx, c4[2]) == halves);
  for (int k = 1; k < 4; ++k) CHECK(c4[static_cast<std::size_t>(k)] >= c4[static_cast<std::size_t>(k - 1)]);
  for (std::size_t k = 0; k < sx.size(); ++k) {  // every point owned by the brick that holds it
    const auto b = d4.brick(d4.owner(sx[k], sy[k], sz[k]));
    CHECK((sx[k] >= b[0] && sx[k] < b[3]));
  }

  // Groups of 0 and 1 points: 3 points on 8 ranks; and no points at all.
  const std::vector<double> px{0.1, 0.5, 0.9}, py{0.2, 0.2, 0.7}, pz{0.3, 0.6, 0.6};
  for (const auto& [x, y, z] : {std::tuple{px, py, pz}, std::tuple{std::vector<double>{}, std::vector<double>{}, std::vector<double>{}}}) {
    const Decomposition d = Decomposition::balanced(processor_grid(8), x, y, z);
    for (std::size_t k = 0; k < x.size(); ++k) {
      const int r = d.owner(x[k], y[k], z[k]);
      REQUIRE((r >= 0 && r < 8));
      const auto b = d.brick(r);
      CHECK((x[k] >= b[0] && x[k] < b[3] && y[k] >= b[1] && y[k] < b[4] && z[k] >= b[2] && z[k] < b[5]));
    }
    for (int r = 0; r < 8; ++r) {
      const auto b = d.brick(r);
      CHECK((b[0] <= b[3] && b[1] <= b[4] && b[2] <= b[5] && b[0] >= 0 && b[3] <= 1));
    }
  }
}
