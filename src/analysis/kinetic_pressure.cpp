#include "analysis/kinetic_pressure.hpp"

#include <stdexcept>

namespace dustdem::analysis {

KineticPressure kinetic_pressure(const std::vector<double>& position, const std::vector<double>& velocity, double m, double volume) {
  if (position.size() != velocity.size() || position.size() % 3 != 0)
    throw std::invalid_argument("kinetic_pressure: positions and velocities must both be [N,3]");
  const std::size_t n = position.size() / 3;
  KineticPressure out;
  if (n == 0) return out;
  double mean_x[3] = {0, 0, 0}, mean_v[3] = {0, 0, 0}, v2 = 0;
  for (std::size_t k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) {
      mean_x[c] += position[3 * k + c] / static_cast<double>(n);
      mean_v[c] += velocity[3 * k + c] / static_cast<double>(n);
      v2 += velocity[3 * k + c] * velocity[3 * k + c];
    }
  double w2 = 0;
  for (int c = 0; c < 3; ++c) {
    double sxx = 0, sxv = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double dx = position[3 * k + c] - mean_x[c], dv = velocity[3 * k + c] - mean_v[c];
      sxx += dx * dx;
      sxv += dx * dv;
    }
    out.slope[c] = sxx > 0 ? sxv / sxx : 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double w = velocity[3 * k + c] - mean_v[c] - out.slope[c] * (position[3 * k + c] - mean_x[c]);
      w2 += w * w;
    }
  }
  out.box = 2.0 / (3.0 * volume) * 0.5 * m * v2;
  out.peculiar = 2.0 / (3.0 * volume) * 0.5 * m * w2;
  return out;
}

}  // namespace dustdem::analysis
