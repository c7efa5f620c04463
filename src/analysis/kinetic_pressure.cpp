#include "analysis/kinetic_pressure.hpp"

#include <stdexcept>

namespace dustdem::analysis {

KineticPressure kinetic_pressure(const std::vector<double>& position, const std::vector<double>& velocity, double m, double a,
                                 double volume) {
  if (position.size() != velocity.size() || position.size() % 3 != 0)
    throw std::invalid_argument("kinetic_pressure: positions and velocities must both be [N,3]");
  const std::size_t n = position.size() / 3;
  KineticPressure out;
  if (n == 0) return out;
  double mean[3] = {0, 0, 0};
  for (std::size_t k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) mean[c] += (velocity[3 * k + c] - a * position[3 * k + c]) / static_cast<double>(n);
  double v2 = 0, w2 = 0;
  for (std::size_t k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) {
      const double v = velocity[3 * k + c], w = v - a * position[3 * k + c] - mean[c];
      v2 += v * v;
      w2 += w * w;
    }
  out.box = 2.0 / (3.0 * volume) * 0.5 * m * v2;
  out.peculiar = 2.0 / (3.0 * volume) * 0.5 * m * w2;
  return out;
}

}  // namespace dustdem::analysis
