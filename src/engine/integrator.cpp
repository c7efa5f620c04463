#include "engine/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "engine/particle_arrays.hpp"

namespace dustdem {

KickSums& KickSums::operator+=(const KickSums& o) {
  vv += o.vv;
  xv += o.xv;
  xx += o.xx;
  v += o.v;
  x += o.x;
  return *this;
}

double Integrator::kick_drift_wrap(Particles& p, const Domain& dom, double L_new, double Ldot_new, std::int64_t step) const {
  const auto n = static_cast<std::int64_t>(p.size());
  const double dt = dt_, hm = 0.5 * dt_ / m_, hi = 0.5 * dt_ / I_;
  // MODEL §6.1: the closed form at t^{n+1}. §6.3: a particle leaving through a face
  // re-enters as its image, velocity converted. It moves < r1 per step (checked below), so
  // one shift per axis suffices; written branch-free so the loop vectorizes.
  const double half = 0.5 * L_new, Ldot = Ldot_new;
  const auto wrap = [L_new, half, Ldot](double& xc, double& vc) {
    const double shift = (xc < -half ? 1.0 : 0.0) - (xc >= half ? 1.0 : 0.0);
    xc += shift * L_new;
    vc += shift * Ldot;
  };
  DUSTDEM_PARTICLE_ARRAYS(p);
  double v2max = 0, finite_probe = 0;
#pragma omp parallel for simd schedule(static) reduction(max : v2max) reduction(+ : finite_probe) if (dom.parallel(n))
  for (std::int64_t k = 0; k < n; ++k) {
    vx[k] += hm * fx[k]; vy[k] += hm * fy[k]; vz[k] += hm * fz[k];  // MODEL §5 step 1
    wx[k] += hi * tx[k]; wy[k] += hi * ty[k]; wz[k] += hi * tz[k];
    const double v2 = vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k];
    v2max = v2 > v2max ? v2 : v2max;
    finite_probe += v2 + wx[k] + wy[k] + wz[k];  // NaN or inf anywhere survives the sum
    x[k] += dt * vx[k]; y[k] += dt * vy[k]; z[k] += dt * vz[k];  // step 2
    wrap(x[k], vx[k]);                                             // step 3
    wrap(y[k], vy[k]);
    wrap(z[k], vz[k]);
  }
  if (!(v2max * dt * dt <= r1_ * r1_) || !std::isfinite(finite_probe)) {
    for (std::int64_t k = 0; k < n; ++k) {
      const double v2 = p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k];
      if (!(v2 * dt * dt <= r1_ * r1_) || !std::isfinite(v2 + p.wx[k] + p.wy[k] + p.wz[k]))
        throw std::runtime_error(fmt::format("blow-up at step {}: particle id {} has |v| dt = {:.3g} r1 (limit 1 r1) "
                                             "or a non-finite state", step, p.id[k], std::sqrt(v2) * dt / r1_));
    }
  }
  return std::sqrt(v2max) * dt;
}

KickSums Integrator::second_kick(Particles& p, const Domain& dom, std::size_t n, const BlockForces& forces_of) const {
  const double hm = 0.5 * dt_ / m_, hi = 0.5 * dt_ / I_;
  return dom.sum_blocks(static_cast<std::int64_t>(n), KickSums{}, [&p, &forces_of, hm, hi](std::int64_t begin, std::int64_t end) {
    if (forces_of) forces_of(begin, end);
    // The restrict locals are declared inside the block: captured from outside, they would be
    // reached through the closure and lose their no-alias promise (the loop stops vectorizing).
    DUSTDEM_PARTICLE_ARRAYS(p);
    double vvx = 0, vvy = 0, vvz = 0, xvx = 0, xvy = 0, xvz = 0, xxx = 0, xxy = 0, xxz = 0;
    double svx = 0, svy = 0, svz = 0, sx = 0, sy = 0, sz = 0;
#pragma omp simd reduction(+ : vvx, vvy, vvz, xvx, xvy, xvz, xxx, xxy, xxz, svx, svy, svz, sx, sy, sz)
    for (std::int64_t k = begin; k < end; ++k) {
      vx[k] += hm * fx[k]; vy[k] += hm * fy[k]; vz[k] += hm * fz[k];
      wx[k] += hi * tx[k]; wy[k] += hi * ty[k]; wz[k] += hi * tz[k];
      vvx += vx[k] * vx[k]; vvy += vy[k] * vy[k]; vvz += vz[k] * vz[k];
      xvx += x[k] * vx[k]; xvy += y[k] * vy[k]; xvz += z[k] * vz[k];
      xxx += x[k] * x[k]; xxy += y[k] * y[k]; xxz += z[k] * z[k];
      svx += vx[k]; svy += vy[k]; svz += vz[k];
      sx += x[k]; sy += y[k]; sz += z[k];
    }
    return KickSums{{vvx, vvy, vvz}, {xvx, xvy, xvz}, {xxx, xxy, xxz}, {svx, svy, svz}, {sx, sy, sz}};
  }, &dom.kick_split());
}

}  // namespace dustdem
