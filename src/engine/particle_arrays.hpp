#pragma once
// The restrict-qualified local pointers of the particle loops, declared once. GCC vectorizes a
// loop over SoA arrays only if it knows the arrays do not alias; it honours __restrict on
// local pointers but not on the members of a struct of pointers (measured in session 1), so
// this is a macro that declares locals. Unused ones are [[maybe_unused]]. Below it, the same
// arrays as the contact lanes read them.
#include "simd_lanes.hpp"
#include "state/particles.hpp"

// NOLINTBEGIN(cppcoreguidelines-macro-usage)
#define DUSTDEM_PARTICLE_ARRAYS(p)                                  \
  [[maybe_unused]] double* __restrict x = (p).x.data();            \
  [[maybe_unused]] double* __restrict y = (p).y.data();            \
  [[maybe_unused]] double* __restrict z = (p).z.data();            \
  [[maybe_unused]] double* __restrict vx = (p).vx.data();          \
  [[maybe_unused]] double* __restrict vy = (p).vy.data();          \
  [[maybe_unused]] double* __restrict vz = (p).vz.data();          \
  [[maybe_unused]] double* __restrict wx = (p).wx.data();          \
  [[maybe_unused]] double* __restrict wy = (p).wy.data();          \
  [[maybe_unused]] double* __restrict wz = (p).wz.data();          \
  [[maybe_unused]] double* __restrict qw = (p).qw.data();          \
  [[maybe_unused]] double* __restrict qx = (p).qx.data();          \
  [[maybe_unused]] double* __restrict qy = (p).qy.data();          \
  [[maybe_unused]] double* __restrict qz = (p).qz.data();          \
  [[maybe_unused]] const double* __restrict fx = (p).fx.data();    \
  [[maybe_unused]] const double* __restrict fy = (p).fy.data();    \
  [[maybe_unused]] const double* __restrict fz = (p).fz.data();    \
  [[maybe_unused]] const double* __restrict tx = (p).tx.data();    \
  [[maybe_unused]] const double* __restrict ty = (p).ty.data();    \
  [[maybe_unused]] const double* __restrict tz = (p).tz.data()
// NOLINTEND(cppcoreguidelines-macro-usage)

namespace dustdem {

// The arrays the contact lanes read, by particle index (the contact pass, the contact detection).
inline lanes::ParticleFields particle_fields(const Particles& p) {
  return {p.x.data(),  p.y.data(),  p.z.data(),  p.vx.data(), p.vy.data(), p.vz.data(), p.wx.data(),
          p.wy.data(), p.wz.data(), p.qw.data(), p.qx.data(), p.qy.data(), p.qz.data()};
}

}  // namespace dustdem
