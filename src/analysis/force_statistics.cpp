#include "analysis/force_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace dustdem::analysis {

std::vector<CumulativePoint> cumulative_distribution(std::vector<double> forces) {
  std::sort(forces.begin(), forces.end());
  const double n = static_cast<double>(forces.size());
  std::vector<CumulativePoint> out;
  for (std::size_t k = 0; k < forces.size();) {
    std::size_t e = k;
    while (e < forces.size() && forces[e] == forces[k]) ++e;
    out.push_back({forces[k], static_cast<double>(k) / n, static_cast<double>(e) / n});
    k = e;
  }
  return out;
}

std::vector<HistogramBin> differential_distribution(const std::vector<double>& forces, double delta) {
  if (forces.empty()) return {};
  if (!(delta > 0)) throw std::invalid_argument(fmt::format("force histogram: bin width {} is not positive", delta));
  // The bin count follows from the force range, so it is bounded before anything is
  // allocated: one corrupt or blown-up force of 1e5 F_c would otherwise ask for 1e8 bins.
  const auto [fmin, fmax] = std::minmax_element(forces.begin(), forces.end());
  for (std::size_t k = 0; k < forces.size(); ++k)
    if (!std::isfinite(forces[k])) throw std::invalid_argument(fmt::format("force histogram: force {} = {} is not finite", k, forces[k]));
  const double span = std::floor(*fmax / delta + 0.5) - std::floor(*fmin / delta + 0.5) + 1;
  if (span > static_cast<double>(kMaxHistogramBins))
    throw std::invalid_argument(fmt::format("force histogram: forces from {:.6g} to {:.6g} F_c in bins of {} F_c need {:.4g} bins, more "
                                            "than the {} allowed (a force this large means a corrupt snapshot or a run that blew up)",
                                            *fmin, *fmax, delta, span, kMaxHistogramBins));
  std::vector<std::int64_t> bin(forces.size());
  for (std::size_t k = 0; k < forces.size(); ++k) bin[k] = static_cast<std::int64_t>(std::floor(forces[k] / delta + 0.5));
  const auto [lo, hi] = std::minmax_element(bin.begin(), bin.end());
  std::vector<std::int64_t> counts(static_cast<std::size_t>(*hi - *lo + 1), 0);
  for (auto b : bin) ++counts[static_cast<std::size_t>(b - *lo)];
  std::vector<HistogramBin> out;
  const double norm = 1.0 / (static_cast<double>(forces.size()) * delta);
  for (std::size_t k = 0; k < counts.size(); ++k)
    out.push_back({static_cast<double>(*lo + static_cast<std::int64_t>(k)) * delta, static_cast<double>(counts[k]) * norm, counts[k]});
  return out;
}

ForceSummary summarize(const std::vector<double>& forces, double threshold) {
  ForceSummary s;
  s.n = static_cast<std::int64_t>(forces.size());
  if (forces.empty()) return s;
  double sum = 0, sum_bearing = 0;
  std::int64_t free_count = 0;
  for (double f : forces) {
    sum += f;
    s.max_abs = std::max(s.max_abs, std::fabs(f));
    if (std::fabs(f) < threshold) ++free_count;
    else sum_bearing += f;
  }
  s.mean = sum / static_cast<double>(s.n);
  s.force_free_fraction = static_cast<double>(free_count) / static_cast<double>(s.n);
  const std::int64_t bearing = s.n - free_count;
  s.mean_bearing = bearing > 0 ? sum_bearing / static_cast<double>(bearing) : 0.0;
  return s;
}

double dead_end_fraction(std::int64_t n, const std::vector<std::int64_t>& pairs) {
  std::vector<std::vector<std::int64_t>> nb(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k + 1 < pairs.size(); k += 2) {
    nb[pairs[k]].push_back(pairs[k + 1]);
    nb[pairs[k + 1]].push_back(pairs[k]);
  }
  std::vector<std::int64_t> degree(static_cast<std::size_t>(n)), queue;
  std::vector<char> removed(static_cast<std::size_t>(n), 0);
  for (std::int64_t p = 0; p < n; ++p) {
    degree[p] = static_cast<std::int64_t>(nb[p].size());
    if (degree[p] <= 1) queue.push_back(p);
  }
  std::int64_t pruned = 0;
  while (!queue.empty()) {
    const std::int64_t p = queue.back();
    queue.pop_back();
    if (removed[p]) continue;
    removed[p] = 1;
    ++pruned;
    for (auto q : nb[p])
      if (!removed[q] && --degree[q] <= 1) queue.push_back(q);
  }
  return n > 0 ? static_cast<double>(pruned) / static_cast<double>(n) : 0.0;
}

}  // namespace dustdem::analysis
