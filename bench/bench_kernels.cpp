// Micro-benchmark of the JKR force kernel: z(x) per second by the y(x) table and by the
// closed form, scalar loop and vectorized (omp simd) loop. Prints; asserts nothing.
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "jkr.hpp"

using namespace dustdem;

namespace {

template <class F>
double rate(const char* label, std::size_t n, int repeats, F&& body) {
  body();  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < repeats; ++r) body();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double per_s = static_cast<double>(n) * repeats / s;
  std::printf("%-34s %10.3e evaluations/s  (%6.2f ns each)\n", label, per_s, 1e9 / per_s);
  return per_s;
}

}  // namespace

int main() {
  const std::size_t n = 1 << 16;
  std::mt19937_64 rng(1);
  // Contact states of a compression: mostly near equilibrium x ≈ 1, some tension and compression.
  std::normal_distribution<double> g(1.0, 0.5);
  std::vector<double> x(n), z(n);
  for (auto& v : x) { v = g(rng); v = v < jkr::x_break ? jkr::x_break : (v > 20 ? 20 : v); }
  const jkr::YTable table;
  const int reps = 400;
  double sink = 0;

  const double closed_scalar = rate("closed form, scalar", n, reps / 10, [&] {
    for (std::size_t i = 0; i < n; ++i) z[i] = jkr::z_closed_form(x[i]);
    sink += z[n / 2];
  });
  const double closed_simd = rate("closed form, omp simd", n, reps / 10, [&] {
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) z[i] = jkr::z_closed_form(x[i]);
    sink += z[n / 3];
  });
  const double table_scalar = rate("table, scalar (y(x) per call)", n, reps, [&] {
    for (std::size_t i = 0; i < n; ++i) z[i] = table.z(x[i]);
    sink += z[n / 4];
  });
  const double table_simd = rate("table, batched omp simd", n, reps, [&] {
    table.z_batch(x.data(), z.data(), n);
    sink += z[n / 5];
  });
  std::printf("table/closed speed-up: scalar %.1fx, vectorized %.1fx (sink %g)\n",
              table_scalar / closed_scalar, table_simd / closed_simd, sink);
  return 0;
}
