// The brick decomposition as pure functions (no MPI needed): the processor grid for any rank
// count, quantile cuts that balance a clustered (fractal-like) particle set, owners and the
// periodic distance to a brick against brute force.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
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
