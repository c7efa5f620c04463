#pragma once
// A hit-and-stick aggregate (MODEL §9): monomer centres, the bond tree, and how it was made.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "vec3.hpp"

namespace dustdem {

struct Bond {
  std::int64_t i, j;
};

struct Aggregate {
  std::string generator;            // "bcca" or "bpca"
  std::uint64_t seed = 0;
  double radius = 0;                // r1 [m]
  std::vector<Vec3> positions;      // centres [m], centre of mass at the origin
  std::vector<Bond> bonds;          // N − 1 touching pairs
  // Growth history for the fractal fit: cluster size and radius of gyration [m] per
  // hierarchy level (BCCA: geometric mean over the clusters of a level) or growth stage (BPCA).
  std::vector<double> history_n, history_rg;
};

enum class AggregateType { Bcca, Bpca };

// MODEL §9. Throws std::invalid_argument for N < 2 or (BCCA) N not a power of two.
Aggregate generate_aggregate(AggregateType type, std::int64_t n, std::uint64_t seed, double radius);

}  // namespace dustdem
