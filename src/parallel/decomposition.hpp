#pragma once
// Which rank owns which part of the box: a 3-D grid of bricks in scaled coordinates
// s = x/L + 1/2 ∈ [0, 1)³, so the bricks shrink with the box. The cuts follow the particles,
// not the volume: a porous aggregate fills a few per cent of the box at the start, and equal
// bricks would leave most ranks idle. So the x cuts lie at particle quantiles, then the y cuts
// at quantiles within each x slab, then the z cuts within each column (recursive quantiles).
// Every rank holds only its own particles' coordinates: each cut is found by bisection on the
// global count of particles below it (integer counts summed over the ranks, exact in any
// order), so every rank computes the same cuts, and no rank ever holds all coordinates
// (3 × 8 N bytes each: 400 MB per rank at 2^24).
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace dustdem {

struct ProcessorGrid {
  int nx = 1, ny = 1, nz = 1;
  int size() const { return nx * ny * nz; }
  bool operator==(const ProcessorGrid&) const = default;
};

// The most cubic nx ≥ ny ≥ nz with nx ny nz = ranks (a prime R gives R × 1 × 1).
ProcessorGrid processor_grid(int ranks);

class Decomposition {
 public:
  Decomposition() = default;
  // Element by element, the sum of a vector of counts over all ranks (every rank calls it
  // with a vector of the same length; on one process the identity).
  using SumOverRanks = std::function<std::vector<std::int64_t>(const std::vector<std::int64_t>&)>;
  // Cuts at the quantiles of all ranks' particles (this rank's scaled coordinates in [0, 1),
  // one array per axis): cut k of n parts of m ≥ 2 particles has clamp(k m / n, 1, m − 1) of
  // them below it, or more where ties allow no such cut (then it lies just above the ties).
  // Collective.
  static Decomposition balanced(ProcessorGrid grid, const std::vector<double>& sx, const std::vector<double>& sy,
                                const std::vector<double>& sz, const SumOverRanks& sum);
  // The same on one process (all particles given).
  static Decomposition balanced(ProcessorGrid grid, const std::vector<double>& sx, const std::vector<double>& sy,
                                const std::vector<double>& sz);
  bool operator==(const Decomposition&) const = default;
  const ProcessorGrid& grid() const { return grid_; }
  // The rank whose brick holds s (each coordinate in [0, 1)).
  int owner(double sx, double sy, double sz) const;
  // Squared distance from s to rank r's brick through the periodic box of edge L [m²].
  double distance2(int r, double sx, double sy, double sz, double L) const;
  // Brick of rank r: lower and upper corner in scaled coordinates.
  std::array<double, 6> brick(int r) const;

 private:
  ProcessorGrid grid_;
  std::vector<double> x_cuts_;                 // nx + 1
  std::vector<std::vector<double>> y_cuts_;    // per x slab: ny + 1
  std::vector<std::vector<double>> z_cuts_;    // per (x, y) column: nz + 1
};

// max / mean particles per rank.
double imbalance(const std::vector<long long>& per_rank);

}  // namespace dustdem
