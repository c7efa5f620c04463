#pragma once
// Rolling, sliding and twisting springs with their inelastic limits (MODEL §4, Wada et al.
// 2007). Pure functions of the contact pointers n_i, n_j (lab frame, unit vectors from each
// centre to the contact point), the normal n_c (unit, from j to i) and the twist angle φ.
#include <limits>

#include "vec3.hpp"

namespace dustdem::tangential {

struct Params {
  double r1 = 0;         // monomer radius [m]
  double R = 0;          // reduced radius r1/2 [m]
  double k_r = 0;        // rolling spring [N/m]
  double k_s = 0;        // sliding spring [N/m]
  double k_t = 0;        // twisting spring [N m/rad]
  double xi_crit = 0;    // critical rolling displacement [m]
  double zeta_crit = 0;  // critical sliding displacement [m]
  double phi_crit = 0;   // critical twisting angle [rad]
};

// MODEL §4.3 displacements.
constexpr Vec3 rolling_displacement(const Params& p, Vec3 n_i, Vec3 n_j) { return p.R * (n_i + n_j); }
constexpr Vec3 sliding_displacement(const Params& p, Vec3 n_i, Vec3 n_j, Vec3 n_c) {
  const Vec3 dn = n_i - n_j;
  return p.r1 * (dn - dot(dn, n_c) * n_c);
}

// MODEL §4.4 spring energies.
constexpr double rolling_energy(const Params& p, Vec3 xi) { return 0.5 * p.k_r * dot(xi, xi); }
constexpr double sliding_energy(const Params& p, Vec3 zeta) { return 0.5 * p.k_s * dot(zeta, zeta); }
constexpr double twisting_energy(const Params& p, double phi) { return 0.5 * p.k_t * phi * phi; }

struct Dissipation {
  double roll = 0, slide = 0, twist = 0;  // energy removed from each spring this step [J]
  bool pointers_moved = false;            // a sliding or rolling correction was applied (read by
                                          // the tests: the engine stores the pointers every step)
};

// True when any spring is past its MODEL §4.5 limit (cheap, squared compares: the common
// path of a slow compression never pays for the correction).
[[gnu::always_inline]] inline bool beyond_limits(const Params& p, Vec3 n_c, Vec3 n_i, Vec3 n_j, double phi) {
  const Vec3 zeta = sliding_displacement(p, n_i, n_j, n_c), xi = rolling_displacement(p, n_i, n_j);
  return dot(zeta, zeta) > p.zeta_crit * p.zeta_crit || dot(xi, xi) > p.xi_crit * p.xi_crit || std::fabs(phi) > p.phi_crit;
}

namespace detail {
// MODEL §4.5 pointer move for a displacement u past its limit u_crit: c = (1 − u_crit/|u|) u,
// n_i ← normalize(n_i − α_i c/(2ℓ)), n_j ← normalize(n_j + s α_j c/(2ℓ)), α = 1/(1 − (n·ĉ)²).
// s = +1 (sliding: opposite moves) or −1 (rolling: same moves). False when |c| = |u| − u_crit
// is not positive (to rounding, |u| ≤ u_crit), or when k below is not finite (D_i D_j = 0:
// n ∥ u, or |u|⁴ underflowing for |u| below ~1e-77 m; α is not defined there, and a move of
// |c|/(2ℓ) < 1e-70 would not change a unit vector anyway).
// Written with 3 roots and 2 divisions instead of the formula's 4 and 8 (this runs for a third
// of the contacts of a compressed state every step): ĉ = u/|u| and |c| = |u| − u_crit, so
// α_i c/(2ℓ) = k D_j u with D = |u|² − (n·u)² and k = |c| |u| /(2ℓ D_i D_j) (one division
// for both α), and the two normalizations share one division. lanes::move_pointers_lanes
// repeats these operations in this order.
inline bool move_pointers(Vec3 u, double u_crit, double two_ell, double s, Vec3& n_i, Vec3& n_j) {
  const double uu = dot(u, u), un = std::sqrt(uu);
  const double cn = un - u_crit;
  if (!(cn > 0.0)) return false;
  const double gi = dot(n_i, u), gj = dot(n_j, u);
  const double Di = uu - gi * gi, Dj = uu - gj * gj;
  const double k = (cn * un) / (two_ell * (Di * Dj));
  if (!(k < std::numeric_limits<double>::infinity())) return false;
  const Vec3 mi = n_i - (k * Dj) * u, mj = n_j + (s * k * Di) * u;
  const double li = norm(mi), lj = norm(mj);
  const double inv = 1.0 / (li * lj);
  n_i = (lj * inv) * mi;
  n_j = (li * inv) * mj;
  return true;
}
}  // namespace detail

// MODEL §4.5: move the pointers so the sliding and then the rolling displacement sit at
// their critical values, and clamp |φ| ≤ φ_crit symmetrically (the [DS] one-sided clamp is a
// bug). The energy each spring loses is returned as dissipated (exact U before − U after).
[[gnu::noinline]] inline Dissipation apply_inelastic_limits(const Params& p, Vec3 n_c, Vec3& n_i, Vec3& n_j, double& phi) {
  Dissipation lost;
  // 1. sliding: n_i and n_j move in opposite directions, ξ unchanged to first order.
  const Vec3 zeta = sliding_displacement(p, n_i, n_j, n_c);
  if (dot(zeta, zeta) > p.zeta_crit * p.zeta_crit &&  // squared compare: no root on the common path
      detail::move_pointers(zeta, p.zeta_crit, 2.0 * p.r1, +1.0, n_i, n_j)) {
    lost.slide = sliding_energy(p, zeta) - sliding_energy(p, sliding_displacement(p, n_i, n_j, n_c));
    lost.pointers_moved = true;
  }
  // 2. rolling: both pointers move the same way, ζ unchanged to first order.
  const Vec3 xi = rolling_displacement(p, n_i, n_j);
  if (dot(xi, xi) > p.xi_crit * p.xi_crit && detail::move_pointers(xi, p.xi_crit, 2.0 * p.R, -1.0, n_i, n_j)) {
    lost.roll = rolling_energy(p, xi) - rolling_energy(p, rolling_displacement(p, n_i, n_j));
    lost.pointers_moved = true;
  }
  // 3. twisting, symmetric clamp.
  if (std::fabs(phi) > p.phi_crit) {
    const double before = twisting_energy(p, phi);
    phi = std::copysign(p.phi_crit, phi);
    lost.twist = before - twisting_energy(p, phi);
  }
  return lost;
}

struct ForceTorque {
  Vec3 force_i;   // tangential force on i (force on j is −force_i)
  Vec3 torque_i;  // total spring torque on i
  Vec3 torque_j;  // total spring torque on j
};

// MODEL §4.4: exact gradients of U_r, U_s, U_t. d is the centre distance |r_ij|.
[[gnu::always_inline]] inline ForceTorque spring_forces(const Params& p, Vec3 n_c, double d, Vec3 n_i, Vec3 n_j, double phi) {
  const Vec3 dn = n_i - n_j;
  const Vec3 zeta = p.r1 * (dn - dot(dn, n_c) * n_c);
  const Vec3 xi = p.R * (n_i + n_j);
  ForceTorque out;
  out.force_i = (p.k_s * (p.r1 / d) * dot(dn, n_c)) * zeta;
  const Vec3 t_roll = (-p.k_r * p.R) * cross(n_i, xi);
  const Vec3 t_twist = (-p.k_t * phi) * n_c;
  out.torque_i = (-p.k_s * p.r1) * cross(n_i, zeta) + t_roll + t_twist;
  out.torque_j = (p.k_s * p.r1) * cross(n_j, zeta) - t_roll - t_twist;
  return out;
}

// MODEL §4.3 twisting update: φ += Δt (ω_i − ω_j)·n̂_mid, n̂_mid = normalize(n_prev + n_c).
[[gnu::always_inline]] inline double twist_increment(Vec3 omega_i, Vec3 omega_j, Vec3 n_prev, Vec3 n_c, double dt) {
  return dt * dot(omega_i - omega_j, normalized(n_prev + n_c));
}

}  // namespace dustdem::tangential
