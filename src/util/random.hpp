#pragma once
// Deterministic random numbers: splitmix64 streams with our own uniform transforms, so the
// same seed gives the same numbers with any standard library and any thread count.
#include <cmath>
#include <cstdint>
#include <numbers>

#include "vec3.hpp"

namespace dustdem {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  // An independent stream for (seed, a, b): used per hierarchy level and per merge.
  static Rng stream(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0) {
    Rng r(seed ^ 0x9E3779B97F4A7C15ull);
    r.state_ ^= r.next() + a * 0xBF58476D1CE4E5B9ull;
    r.state_ ^= r.next() + b * 0x94D049BB133111EBull;
    return r;
  }
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  std::uint64_t below(std::uint64_t n) { return next() % n; }              // bias < 2^-40 for our n
  Vec3 unit_vector() {  // uniform on the sphere (Archimedes)
    const double z = 2.0 * uniform() - 1.0, phi = 2.0 * std::numbers::pi * uniform();
    const double s = std::sqrt(std::fmax(0.0, 1.0 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
  }

 private:
  std::uint64_t state_;
};

}  // namespace dustdem
