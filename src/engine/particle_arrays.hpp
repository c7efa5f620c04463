#pragma once
// The restrict-qualified local pointers of the particle loops, declared once. GCC vectorizes a
// loop over SoA arrays only if it knows the arrays do not alias; it honours __restrict on
// local pointers but not on the members of a struct of pointers (measured in session 1), so
// this is a macro that declares locals. Unused ones are [[maybe_unused]].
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
  [[maybe_unused]] const double* __restrict fx = (p).fx.data();    \
  [[maybe_unused]] const double* __restrict fy = (p).fy.data();    \
  [[maybe_unused]] const double* __restrict fz = (p).fz.data();    \
  [[maybe_unused]] const double* __restrict tx = (p).tx.data();    \
  [[maybe_unused]] const double* __restrict ty = (p).ty.data();    \
  [[maybe_unused]] const double* __restrict tz = (p).tz.data()
// NOLINTEND(cppcoreguidelines-macro-usage)
