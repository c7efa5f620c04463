#include "engine/diagnostics.hpp"

#include <algorithm>

#include "engine/contact_lifecycle.hpp"

namespace dustdem {

namespace {
Vec3 load(const DoubleArray& x, const DoubleArray& y, const DoubleArray& z, std::size_t k) {
  return {x[k], y[k], z[k]};
}
}  // namespace

double peculiar_v2(const KickSums& s, std::size_t count) {
  // MODEL §7 (a departure from the original reference, MODEL §12): the kinetic pressure is carried by the velocities relative to the
  // mean flow. In the shrinking box that flow is linear, u_c(x) = α_c x_c + β_c per axis: α = L̇/L
  // once the network deforms with the box, ≈ 0 while an unpercolated aggregate ignores it. So
  // the flow is the least-squares fit of v_c on x_c, and Σ|w|² the residual of that fit:
  // Σ_c [S_vv − N v̄² − (S_xv − N x̄ v̄)²/(S_xx − N x̄²)]. It removes 6 of 3N degrees of freedom.
  const double n = static_cast<double>(count);
  double total = 0;
  const double vv[3] = {s.vv.x, s.vv.y, s.vv.z}, xv[3] = {s.xv.x, s.xv.y, s.xv.z}, xx[3] = {s.xx.x, s.xx.y, s.xx.z};
  const double sv[3] = {s.v.x, s.v.y, s.v.z}, sx[3] = {s.x.x, s.x.y, s.x.z};
  for (int c = 0; c < 3; ++c) {
    const double var_v = vv[c] - sv[c] * sv[c] / n, cov = xv[c] - sx[c] * sv[c] / n, var_x = xx[c] - sx[c] * sx[c] / n;
    total += var_v - (var_x > 0 ? cov * cov / var_x : 0.0);
  }
  return std::max(total, 0.0);
}

Energies stored_energies(const ContactLaw& law, double mass, double inertia, const Particles& p, const ContactMap& c,
                         const Domain& dom, std::int32_t owned) {
  Energies e;
  const auto sp = law.springs;
  const std::size_t n = std::min(p.size(), static_cast<std::size_t>(owned));
  for (std::size_t k = 0; k < n; ++k) {
    e.kinetic += 0.5 * mass * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]);
    e.rotational += 0.5 * inertia * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]);
  }
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.a[k] >= owned) continue;  // booked by the rank that owns end a
    const SlotGeometry g = slot_geometry(p, c, dom, k);
    const double d = norm(g.r);
    e.normal += law.normal.potential_at(d);
    e.roll += tangential::rolling_energy(sp, tangential::rolling_displacement(sp, g.n_a, g.n_b));
    e.slide += tangential::sliding_energy(sp, tangential::sliding_displacement(sp, g.n_a, g.n_b, (1.0 / d) * g.r));
    e.twist += tangential::twisting_energy(sp, c.phi[k]);
  }
  return e;
}

std::vector<ContactRecord> contact_records(const ContactLaw& law, const Particles& p, const ContactMap& c, const SlotOutputs& out,
                                           const Domain& dom) {
  std::vector<ContactRecord> records(c.size());
  const auto& sp = law.springs;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const SlotGeometry g = slot_geometry(p, c, dom, k);
    records[k] = {p.id[c.a[k]], p.id[c.b[k]], out.x[k], out.F_jkr[k], out.F_damp[k], out.d[k], c.phi[k],
                  tangential::rolling_displacement(sp, g.n_a, g.n_b),
                  tangential::sliding_displacement(sp, g.n_a, g.n_b, normalized(g.r))};
  }
  return records;
}

Vec3 linear_momentum(double mass, const Particles& p) {
  Vec3 s;
  for (std::size_t k = 0; k < p.size(); ++k) s += mass * load(p.vx, p.vy, p.vz, k);
  return s;
}

Vec3 angular_momentum(double mass, double inertia, const Particles& p) {
  Vec3 s;
  for (std::size_t k = 0; k < p.size(); ++k)
    s += mass * cross(load(p.x, p.y, p.z, k), load(p.vx, p.vy, p.vz, k)) + inertia * load(p.wx, p.wy, p.wz, k);
  return s;
}

}  // namespace dustdem
