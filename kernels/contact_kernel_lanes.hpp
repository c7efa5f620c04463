#pragma once
// The contact kernel of contact_kernel.hpp for W contacts at once: JKR from
// the y(x) table + damping along n_c, the twist update and the three springs (MODEL §2-§4).
// The inelastic corrections of MODEL §4.5 are applied in the lanes, masked. A lane whose
// contact breaks (x < x_break), whose x lies past the table, whose compression is not a
// number, or one of whose particles turns by 0.2 rad or more in the step (sin and cos instead of
// the series) is flagged in `LaneOutput::scalar` and its results must be discarded: the caller
// sends that contact through the scalar kernel from its unchanged state. Same operations in the same order as
// the scalar kernel, so an unflagged lane agrees with it to round-off (tests/test_simd_kernel.cpp).
#include <array>

#include "contact_kernel.hpp"
#include "simd_lanes.hpp"

namespace dustdem::lanes {

template <class V>
struct LaneInput {
  Vec3Lanes<V> r;          // x_a − x_b − s L (minimum image) [m]
  Vec3Lanes<V> v;          // v_a − v_b − s L̇ [m/s]
  Vec3Lanes<V> w_a, w_b;   // angular velocities (half step) [rad/s]
  V dt;                    // the step's Δt: 0 for a contact made in this step (MODEL §4.1, §4.3)
};

template <class V>
struct LaneState {         // advanced in registers; stored by the caller for unflagged lanes
  Vec3Lanes<V> pointer_a, pointer_b;  // lab-frame contact pointers (MODEL §4.1)
  V phi;
  Vec3Lanes<V> n_prev;
};

template <class V>
struct LaneOutput {
  Vec3Lanes<V> force_a, torque_a, torque_b;
  V d, x, F_jkr, F_damp;
  V roll = 0, slide = 0, twist = 0;  // energy removed by the MODEL §4.5 limits [J]
  typename V::mask_type moved;       // lanes whose pointers the MODEL §4.5 limits moved (the pass
                                     // stores every pointer; test_simd_kernel compares this with
                                     // the scalar kernel's Dissipation::pointers_moved)
  typename V::mask_type scalar;      // lanes to redo with the scalar kernel
};

// tangential::detail::move_pointers in the lanes of `active`: the pointers move so the
// displacement u sits at u_crit; lanes it leaves unmoved (|c| not positive or k not finite)
// are dropped from `active`.
template <class V>
[[gnu::always_inline]] inline void move_pointers_lanes(typename V::mask_type& active, const Vec3Lanes<V>& u, double u_crit, double two_ell,
                                                       double s, Vec3Lanes<V>& n_i, Vec3Lanes<V>& n_j) {
  const V uu = dot(u, u), un = stdx::sqrt(uu);
  const V cn = un - u_crit;
  const V gi = dot(n_i, u), gj = dot(n_j, u);
  const V Di = uu - gi * gi, Dj = uu - gj * gj;
  const V k = (cn * un) / (two_ell * (Di * Dj));
  active = active && cn > 0.0 && k < std::numeric_limits<double>::infinity();
  const Vec3Lanes<V> mi = n_i - (k * Dj) * u, mj = n_j + (s * k * Di) * u;
  const V li = stdx::sqrt(dot(mi, mi)), lj = stdx::sqrt(dot(mj, mj));
  const V inv = 1.0 / (li * lj);
  where3(active, n_i, (lj * inv) * mi);
  where3(active, n_j, (li * inv) * mj);
}

// tangential::apply_inelastic_limits in the lanes of `active` (MODEL §4.5): sliding, then
// rolling, then the symmetric twist clamp; the energy each spring loses goes to `out`.
template <class V>
[[gnu::always_inline]] inline void apply_inelastic_limits_lanes(const tangential::Params& p, const typename V::mask_type& active,
                                                                const Vec3Lanes<V>& n_c, Vec3Lanes<V>& n_i, Vec3Lanes<V>& n_j, V& phi,
                                                                LaneOutput<V>& out) {
  const Vec3Lanes<V> dn = n_i - n_j;
  const Vec3Lanes<V> zeta = p.r1 * (dn - dot(dn, n_c) * n_c);
  typename V::mask_type slide = active && dot(zeta, zeta) > p.zeta_crit * p.zeta_crit;
  if (stdx::any_of(slide)) {
    move_pointers_lanes(slide, zeta, p.zeta_crit, 2.0 * p.r1, +1.0, n_i, n_j);
    const Vec3Lanes<V> dn2 = n_i - n_j;
    const Vec3Lanes<V> zeta2 = p.r1 * (dn2 - dot(dn2, n_c) * n_c);
    stdx::where(slide, out.slide) = 0.5 * p.k_s * dot(zeta, zeta) - 0.5 * p.k_s * dot(zeta2, zeta2);
  }
  const Vec3Lanes<V> xi = p.R * (n_i + n_j);
  typename V::mask_type roll = active && dot(xi, xi) > p.xi_crit * p.xi_crit;
  if (stdx::any_of(roll)) {
    move_pointers_lanes(roll, xi, p.xi_crit, 2.0 * p.R, -1.0, n_i, n_j);
    const Vec3Lanes<V> xi2 = p.R * (n_i + n_j);
    stdx::where(roll, out.roll) = 0.5 * p.k_r * dot(xi, xi) - 0.5 * p.k_r * dot(xi2, xi2);
  }
  const typename V::mask_type twist = active && stdx::abs(phi) > p.phi_crit;
  if (stdx::any_of(twist)) {
    const V before = 0.5 * p.k_t * phi * phi;
    V clamped = stdx::copysign(V(p.phi_crit), phi);
    stdx::where(twist, phi) = clamped;
    stdx::where(twist, out.twist) = before - 0.5 * p.k_t * phi * phi;
  }
  out.moved = slide || roll;
}

// The four Hermite coefficients of each lane's interval k. With AVX-512, one 256-bit load per
// lane from the interleaved copy of the table and an 8×4 transpose (8 loads, 12 shuffles)
// instead of four gathers (32 single loads and their inserts): the contact pass −2 to −6 %
// (bench/RESULTS.md, session 15). The same values either way.
template <class V>
[[gnu::always_inline]] inline std::array<V, 4> interval_coefficients(const jkr::YTable::Coefficients& c, const IndicesFor<V>& k) {
#if defined(__AVX512F__)
  if constexpr (std::is_same_v<V, stdx::native_simd<double>> && V::size() == 8) {
    alignas(32) std::int32_t kk[8];
    k.copy_to(kk, stdx::vector_aligned);
    __m512d z[4];  // lanes i and i + 4
    for (int i = 0; i < 4; ++i)
      z[i] = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(c.interleaved + 4 * static_cast<std::ptrdiff_t>(kk[i]))),
                                _mm256_load_pd(c.interleaved + 4 * static_cast<std::ptrdiff_t>(kk[i + 4])), 1);
    const __m512d t0 = _mm512_unpacklo_pd(z[0], z[1]), t1 = _mm512_unpackhi_pd(z[0], z[1]);
    const __m512d t2 = _mm512_unpacklo_pd(z[2], z[3]), t3 = _mm512_unpackhi_pd(z[2], z[3]);
    const __m512i even = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), odd = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    return {V(_mm512_permutex2var_pd(t0, even, t2)), V(_mm512_permutex2var_pd(t1, even, t3)),
            V(_mm512_permutex2var_pd(t0, odd, t2)), V(_mm512_permutex2var_pd(t1, odd, t3))};
  }
#endif
  return {gather<V>(c.c0, k), gather<V>(c.c1, k), gather<V>(c.c2, k), gather<V>(c.c3, k)};
}

// MODEL §2: z(x) from the y(x) table of jkr::YTable (the same Hermite cubic as
// YTable::interpolate); x must lie in [x_break, x_max] (other lanes are flagged and clamped).
template <class V>
[[gnu::always_inline]] inline V jkr_z_lanes(const jkr::YTable::Coefficients& c, double inv_h, int last, V x) {
  using I = IndicesFor<V>;
  const V u = x - jkr::x_break_value;
  V u_pos = u;
  stdx::where(u < 0.0, u_pos) = 0.0;
  const V s = stdx::sqrt(u_pos) * inv_h;
  I k = stdx::static_simd_cast<I>(s);
  stdx::where(k > last, k) = last;
  const V t = s - stdx::static_simd_cast<V>(k);
  const auto [c0, c1, c2, c3] = interval_coefficients<V>(c, k);
  const V y = c0 + t * (c1 + t * (c2 + t * c3));
  const V y3 = y * y * y;  // jkr::z_of_y
  return 4.0 * (y3 * y3 - y3);
}

template <class V>
[[gnu::always_inline]] inline LaneOutput<V> evaluate_contact_lanes(const ContactLaw& law, const LaneInput<V>& in, LaneState<V>& st) {
  const tangential::Params& p = law.springs;
  const jkr::YTable& table = *law.normal.table;
  LaneOutput<V> out;
  const V d = stdx::sqrt(dot(in.r, in.r));
  out.d = d;
  out.x = (law.normal.two_r1 - d) * law.normal.inv_delta0;  // JkrNormalLaw::compression
  // MODEL §4.1 the pointers' turn, from the half-angle series: a lane whose particle turns by
  // 0.2 rad or more in the step (none seen in a compression) takes the scalar kernel's sin and cos.
  const V h2_a = 0.25 * dot(in.w_a, in.w_a) * in.dt * in.dt, h2_b = 0.25 * dot(in.w_b, in.w_b) * in.dt * in.dt;
  // MODEL §2 breaking and the table's range; the negated compare also catches NaN.
  out.scalar = !(out.x >= jkr::x_break && out.x <= table.x_max() && h2_a < kSmallHalfAngle2 && h2_b < kSmallHalfAngle2);
  V x_in_table = out.x;
  stdx::where(out.scalar, x_in_table) = 0.0;  // flagged lanes: any in-range value, discarded
  const Vec3Lanes<V> n_c = (1.0 / d) * in.r;
  out.F_jkr = law.normal.Fc * jkr_z_lanes<V>(table.coefficients(), table.inv_h(),
                                             table.last_interval(), x_in_table);
  out.F_damp = -law.damping * dot(in.v, n_c);  // MODEL §3, damping::normal_force
  // MODEL §4.3 twisting, with ω^{n+1/2} and the mid-step normal (tangential::twist_increment).
  const Vec3Lanes<V> mid = st.n_prev + n_c;
  st.phi = st.phi + in.dt * dot(in.w_a - in.w_b, (1.0 / stdx::sqrt(dot(mid, mid))) * mid);
  st.n_prev = n_c;
  st.pointer_a = turn_pointer(st.pointer_a, in.w_a, in.dt, h2_a);
  st.pointer_b = turn_pointer(st.pointer_b, in.w_b, in.dt, h2_b);
  Vec3Lanes<V>& n_a = st.pointer_a;
  Vec3Lanes<V>& n_b = st.pointer_b;
  out.moved = typename V::mask_type(false);
  if (law.inelastic) {  // MODEL §4.5, tangential::beyond_limits, then the corrections
    const Vec3Lanes<V> dn = n_a - n_b;
    const Vec3Lanes<V> zeta = p.r1 * (dn - dot(dn, n_c) * n_c);
    const Vec3Lanes<V> xi = p.R * (n_a + n_b);
    const typename V::mask_type beyond = !out.scalar && (dot(zeta, zeta) > p.zeta_crit * p.zeta_crit ||
                                                         dot(xi, xi) > p.xi_crit * p.xi_crit || stdx::abs(st.phi) > p.phi_crit);
    if (stdx::any_of(beyond)) apply_inelastic_limits_lanes(p, beyond, n_c, n_a, n_b, st.phi, out);
  }
  // MODEL §4.4 spring forces and torques (tangential::spring_forces).
  const Vec3Lanes<V> dn = n_a - n_b;
  const V dn_c = dot(dn, n_c);
  const Vec3Lanes<V> zeta = p.r1 * (dn - dn_c * n_c);
  const Vec3Lanes<V> xi = p.R * (n_a + n_b);
  const Vec3Lanes<V> force_t = (p.k_s * (p.r1 / d) * dn_c) * zeta;
  const Vec3Lanes<V> t_roll = (-p.k_r * p.R) * cross(n_a, xi);
  const Vec3Lanes<V> t_twist = (-p.k_t * st.phi) * n_c;
  out.torque_a = (-p.k_s * p.r1) * cross(n_a, zeta) + t_roll + t_twist;
  out.torque_b = (p.k_s * p.r1) * cross(n_b, zeta) - t_roll - t_twist;
  out.force_a = (out.F_jkr + out.F_damp) * n_c + force_t;
  return out;
}

}  // namespace dustdem::lanes
