// Analysis on tiny synthetic inputs with known answers (MODEL §8.4).
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "analysis/force_statistics.hpp"
#include "analysis/kinetic_pressure.hpp"

using namespace dustdem::analysis;

TEST_CASE("cumulative distribution of a hand-made force list") {
  // Forces in units of F_c: −0.5, 0, 0, 0.25, 1.
  const auto c = cumulative_distribution({0.25, 0.0, -0.5, 1.0, 0.0});
  REQUIRE(c.size() == 4);
  CHECK(c[0].F == -0.5);
  CHECK(c[0].below == 0.0);
  CHECK(c[0].at_or_below == doctest::Approx(0.2));
  CHECK(c[1].F == 0.0);
  CHECK(c[1].below == doctest::Approx(0.2));  // the f_cum jump at F = 0: 0.2 → 0.6
  CHECK(c[1].at_or_below == doctest::Approx(0.6));
  CHECK(c[2].at_or_below == doctest::Approx(0.8));
  CHECK(c[3].at_or_below == doctest::Approx(1.0));
  CHECK(cumulative_distribution({}).empty());
}

TEST_CASE("differential distribution: bins centred on multiples of delta, p = count/(N delta)") {
  const std::vector<double> f = {0.004, 0.006, 0.0149, 0.016, -0.004, 0.031};
  const auto h = differential_distribution(f, 0.01);
  // bins: 0 (−0.005..0.005): 0.004, −0.004; 1: 0.006, 0.0149; 2: 0.016; 3: 0.031
  REQUIRE(h.size() == 4);
  CHECK(h[0].centre == doctest::Approx(0.0));
  CHECK(h[0].count == 2);
  CHECK(h[1].count == 2);
  CHECK(h[2].count == 1);
  CHECK(h[3].count == 1);
  CHECK(h[3].centre == doctest::Approx(0.03));
  CHECK(h[0].p == doctest::Approx(2.0 / (6 * 0.01)));
  double integral = 0;
  for (const auto& b : h) integral += b.p * 0.01;
  CHECK(integral == doctest::Approx(1.0));
  const auto fine = differential_distribution(f, 0.001);
  CHECK(fine.front().centre == doctest::Approx(-0.004));
  CHECK(fine.back().centre == doctest::Approx(0.031));
  CHECK(fine.size() == 36);
}

TEST_CASE("force summary: mean, force-free fraction, mean over force-bearing contacts, max") {
  const auto s = summarize({0.0, 0.0005, -0.0002, 0.5, -0.1}, 1e-3);
  CHECK(s.n == 5);
  CHECK(s.mean == doctest::Approx(0.4003 / 5));
  CHECK(s.force_free_fraction == doctest::Approx(0.6));
  CHECK(s.mean_bearing == doctest::Approx(0.2));
  CHECK(s.max_abs == doctest::Approx(0.5));
}

TEST_CASE("dead ends: a chain prunes away, a ring survives, a ring with a tail loses the tail") {
  CHECK(dead_end_fraction(5, {0, 1, 1, 2, 2, 3, 3, 4}) == doctest::Approx(1.0));
  CHECK(dead_end_fraction(4, {0, 1, 1, 2, 2, 3, 3, 0}) == doctest::Approx(0.0));
  // ring 0-1-2-3-0 with tail 3-4-5-6
  CHECK(dead_end_fraction(7, {0, 1, 1, 2, 2, 3, 3, 0, 3, 4, 4, 5, 5, 6}) == doctest::Approx(3.0 / 7));
  // an isolated particle counts as a dead end
  CHECK(dead_end_fraction(5, {0, 1, 1, 2, 2, 3, 3, 0}) == doctest::Approx(0.2));
}

TEST_CASE("kinetic pressure: a linear flow plus drift is no pressure; thermal motion on top is") {
  const double m = 2.0, a = -3.0, V = 10.0;
  // Four particles on a square, moving with u = a x + (1, 2, 3).
  std::vector<double> x = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0}, v(12);
  for (std::size_t k = 0; k < 4; ++k)
    for (std::size_t c = 0; c < 3; ++c) v[3 * k + c] = a * x[3 * k + c] + (c + 1.0);
  auto p = kinetic_pressure(x, v, m, V);
  CHECK(std::fabs(p.peculiar) < 1e-14);
  CHECK(p.slope[0] == doctest::Approx(a));
  CHECK(p.slope[1] == doctest::Approx(a));
  // Box frame: Σ |v|² = Σ (a² |x|² + 2 a x·ū + |ū|²) = 4·9 + 0 + 4·14 = 92 → P = (2/3V)·½·m·92.
  CHECK(p.box == doctest::Approx(2.0 / 30.0 * 0.5 * 2.0 * 92.0));
  // Add ±0.5 along x to particles 2 and 3 (both at x = 0, so no part of it is linear in x):
  // thermal energy ½ m (0.25 + 0.25).
  v[6] += 0.5;
  v[9] -= 0.5;
  p = kinetic_pressure(x, v, m, V);
  CHECK(p.peculiar == doctest::Approx(2.0 / 30.0 * 0.5 * 2.0 * 0.5));
  CHECK(p.slope[0] == doctest::Approx(a));
  // An aggregate at rest has no kinetic pressure however it sits in the box.
  CHECK(kinetic_pressure(x, std::vector<double>(12, 0.0), m, V).peculiar == 0.0);
  CHECK_THROWS_AS(kinetic_pressure(x, {1.0, 2.0}, m, V), std::invalid_argument);
}
