#pragma once
// Contact-force statistics of MODEL §8: cumulative and differential distributions, means,
// force-free fraction, and the dead ends of the contact network.
#include <cstdint>
#include <vector>

namespace dustdem::analysis {

// f_cum(<F): for each sorted force F_k, the fraction strictly below and at or below it.
struct CumulativePoint {
  double F, below, at_or_below;
};
std::vector<CumulativePoint> cumulative_distribution(std::vector<double> forces);

// p_diff with bins centred on multiples of Δ: bin k holds [kΔ − Δ/2, kΔ + Δ/2);
// p = count/(N Δ). Bins from the lowest to the highest occupied one, empty ones included.
struct HistogramBin {
  double centre, p;
  std::int64_t count;
};
// Throws std::invalid_argument for a non-finite force, or when the range would need more than
// kMaxHistogramBins bins (forces of ±500 F_c at Δ = 0.001 still fit).
inline constexpr std::int64_t kMaxHistogramBins = std::int64_t{1} << 20;
std::vector<HistogramBin> differential_distribution(const std::vector<double>& forces, double delta);

struct ForceSummary {
  std::int64_t n = 0;
  double mean = 0;
  double force_free_fraction = 0;  // |F| < threshold
  double mean_bearing = 0;         // mean over |F| ≥ threshold
  double max_abs = 0;
};
ForceSummary summarize(const std::vector<double>& forces, double force_free_threshold);

// Fraction of particles removed by iteratively pruning particles with at most one contact
// (dead ends; a tree prunes away entirely, loops survive).
double dead_end_fraction(std::int64_t n_particles, const std::vector<std::int64_t>& pair_ids);

}  // namespace dustdem::analysis
