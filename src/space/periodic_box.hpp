#pragma once
// Cubic periodic box [−L/2, L/2)³ that shrinks as dL/dt = −2 C_v L / t_c (MODEL §6.1).
// Particles are never remapped; only the images move (MODEL §6.2).
#include <cmath>

#include "vec3.hpp"

namespace dustdem {

struct PeriodicBox {
  double L0 = 0;        // initial edge [m]
  double cv = 0;        // compression-rate coefficient C_v
  double tc = 1;        // time unit [s]

  // Exact closed form, evaluated afresh at every step (no accumulation).
  double length(double t) const { return L0 * std::exp(-2.0 * cv * t / tc); }
  double rate(double t) const { return -2.0 * cv * length(t) / tc; }  // L̇ < 0
};

// Minimum-image shift s = round(r/L) for |r| < 1.5 L (positions are kept in the box);
// floor(r/L + 0.5) rather than round(): it vectorizes and ties never occur in practice.
inline double image_shift(double r, double inv_L) { return std::floor(r * inv_L + 0.5); }

// MODEL §6.4: the pair vector r_ab = x_a − x_b − L s_ab with s_ab = round((x_a − x_b)/L),
// and the shift s_ab itself (the relative velocity needs it: v_ab − L̇ s_ab). The one place
// the minimum image is derived; every pair vector in the engine comes from here.
struct MinimumImage {
  Vec3 r;      // [m]
  Vec3 shift;  // s_ab, whole box edges
};
inline MinimumImage minimum_image(Vec3 d, double L, double inv_L) {
  const Vec3 s{image_shift(d.x, inv_L), image_shift(d.y, inv_L), image_shift(d.z, inv_L)};
  return {d - L * s, s};
}

}  // namespace dustdem
