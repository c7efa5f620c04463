#pragma once
// The vocabulary of the vectorised contact kernel: W contacts at a time ("lanes") as values of
// GCC's std::experimental::simd. The width is the build's: 8 doubles with AVX-512, 4 with AVX2,
// 2 with the portable SSE2 baseline; the same source serves every width, and the scalar kernel
// (contact_kernel.hpp) stays the reference it is tested against (tests/test_simd_kernel.cpp).
#include <cstdint>
#include <type_traits>

#include "quaternion.hpp"
// GCC 12 warns "may be used uninitialized" inside its own AVX-512 intrinsics (the undefined
// pass-through register of the unmasked forms, GCC bug 105593, fixed in GCC 13): silenced for
// these system headers only.
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <experimental/simd>
#if defined(__AVX512F__) || defined(__FMA__)
#include <immintrin.h>
#endif
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace dustdem::lanes {

namespace stdx = std::experimental;

// The build's native width, and the matching 32-bit index vector (particle and table indices).
using Doubles = stdx::native_simd<double>;
template <class V>
using IndicesFor = stdx::rebind_simd_t<std::int32_t, V>;

// V of base[index[i]], lane by lane: the compiler emits scalar loads and inserts. Now the y(x)
// table's lookups in builds without AVX-512 (with it they load interleaved intervals). For
// the particle loads of the contact pass this was measured faster than vgatherdpd on the AMD
// VM (19 vs 23 ns per particle-step, bench/RESULTS.md, session 5) but slower on the Intel VM,
// where load_lanes below now gathers (session 16).
template <class V>
[[gnu::always_inline]] inline V gather(const double* __restrict base, const IndicesFor<V>& index) {
  return V([&](auto i) { return base[index[i]]; });
}


// Three components of W lanes, with the arithmetic the kernel needs (mirrors vec3.hpp: same
// operations in the same order, so a lane and the scalar kernel round alike).
template <class V>
struct Vec3Lanes {
  using value_type = V;
  V x, y, z;
};

template <class V> [[gnu::always_inline]] inline Vec3Lanes<V> operator+(const Vec3Lanes<V>& a, const Vec3Lanes<V>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class V> [[gnu::always_inline]] inline Vec3Lanes<V> operator-(const Vec3Lanes<V>& a, const Vec3Lanes<V>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class V> [[gnu::always_inline]] inline Vec3Lanes<V> operator*(const typename Vec3Lanes<V>::value_type& s, const Vec3Lanes<V>& a) { return {s * a.x, s * a.y, s * a.z}; }
// vec3.hpp's mul_add and dot, lane by lane.
// The native widths use the FMA instruction itself: GCC 12's stdx::fma takes the vector apart
// and fuses lane by lane (measured: a third of the vector kernel's instructions).
template <class V>
[[gnu::always_inline]] inline V mul_add(const V& a, const V& b, const V& c) {
#if defined(__FMA__)
  if constexpr (std::is_same_v<V, stdx::native_simd<double>>) {
#if defined(__AVX512F__)
    if constexpr (V::size() == 8) return V(_mm512_fmadd_pd(static_cast<__m512d>(a), static_cast<__m512d>(b), static_cast<__m512d>(c)));
#endif
    if constexpr (V::size() == 4) return V(_mm256_fmadd_pd(static_cast<__m256d>(a), static_cast<__m256d>(b), static_cast<__m256d>(c)));
    if constexpr (V::size() == 2) return V(_mm_fmadd_pd(static_cast<__m128d>(a), static_cast<__m128d>(b), static_cast<__m128d>(c)));
  }
  return stdx::fma(a, b, c);  // other widths (the tests' narrower lanes): correct, lane by lane
#else
  return a * b + c;
#endif
}
template <class V> [[gnu::always_inline]] inline V dot(const Vec3Lanes<V>& a, const Vec3Lanes<V>& b) { return mul_add(a.z, b.z, mul_add(a.y, b.y, a.x * b.x)); }
template <class V> [[gnu::always_inline]] inline Vec3Lanes<V> cross(const Vec3Lanes<V>& a, const Vec3Lanes<V>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// MODEL §6.4 in the lanes, as space/periodic_box.hpp's minimum_image (the same operations, so
// a lane's pair vector is the scalar one to the last bit): r = d − L s with s = round(d/L).
template <class V>
struct MinimumImageLanes {
  Vec3Lanes<V> r, shift;
};
template <class V>
[[gnu::always_inline]] inline MinimumImageLanes<V> minimum_image(const Vec3Lanes<V>& d, double L, double inv_L) {
  const Vec3Lanes<V> s{stdx::floor(d.x * inv_L + 0.5), stdx::floor(d.y * inv_L + 0.5), stdx::floor(d.z * inv_L + 0.5)};
  return {d - L * s, s};
}

// v ← u in the lanes of `m`.
template <class V>
[[gnu::always_inline]] inline void where3(const typename V::mask_type& m, Vec3Lanes<V>& v, const Vec3Lanes<V>& u) {
  stdx::where(m, v.x) = u.x;
  stdx::where(m, v.y) = u.y;
  stdx::where(m, v.z) = u.z;
}

template <class V>
struct QuatLanes {
  V w, x, y, z;
};

// R(q) v as quaternion.hpp's rotate_vector: t = 2 q⃗ × v, v' = v + w t + q⃗ × t.
template <class V>
[[gnu::always_inline]] inline Vec3Lanes<V> rotate_vector(const QuatLanes<V>& q, const Vec3Lanes<V>& v) {
  const Vec3Lanes<V> u{q.x, q.y, q.z};
  const Vec3Lanes<V> t = V(2.0) * cross(u, v);
  return v + q.w * t + cross(u, t);
}

// quaternion.hpp's turn_pointer for lanes whose h2 = ¼|ω|²dt² (given) is below
// kSmallHalfAngle2; the caller sends the others through the scalar kernel.
template <class V>
[[gnu::always_inline]] inline Vec3Lanes<V> turn_pointer(const Vec3Lanes<V>& n, const Vec3Lanes<V>& w, const V& dt, const V& h2) {
  const V s_over_w = 0.5 * dt * half_angle_sinc(h2);
  const Vec3Lanes<V> m = rotate_vector(QuatLanes<V>{half_angle_cos(h2), w.x * s_over_w, w.y * s_over_w, w.z * s_over_w}, n);
  return (1.5 - 0.5 * dot(m, m)) * m;
}

// Loads and stores of W consecutive slots.
template <class V>
[[gnu::always_inline]] inline V load(const double* p) { return V(p, stdx::element_aligned); }
template <class V>
[[gnu::always_inline]] inline void store(double* p, const V& v, const typename V::mask_type& keep) {
  stdx::where(keep, v).copy_to(p, stdx::element_aligned);
}
template <class V>
[[gnu::always_inline]] inline Vec3Lanes<V> load3(const double* x, const double* y, const double* z) { return {load<V>(x), load<V>(y), load<V>(z)}; }
template <class V>
[[gnu::always_inline]] inline void store3(double* x, double* y, double* z, const Vec3Lanes<V>& v, const typename V::mask_type& keep) {
  store(x, v.x, keep);
  store(y, v.y, keep);
  store(z, v.z, keep);
}

#if defined(__AVX512F__)
// The 8 × 8 transpose of doubles in registers: column j of the rows r becomes c[j]
// (c[j][i] = r[i][j]). Three rounds of 8 shuffles: pairs of rows interleaved, then 256-bit
// and 128-bit blocks regrouped.
[[gnu::always_inline]] inline void transpose_8x8(const __m512d (&r)[8], __m512d (&c)[8]) {
  __m512d t[8], u[8];
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm512_unpacklo_pd(r[2 * i], r[2 * i + 1]);      // columns 0, 2, 4, 6 of rows 2i, 2i+1
    t[2 * i + 1] = _mm512_unpackhi_pd(r[2 * i], r[2 * i + 1]);  // columns 1, 3, 5, 7
  }
  for (int i = 0; i < 2; ++i)
    for (int odd = 0; odd < 2; ++odd) {
      u[4 * i + 2 * odd] = _mm512_shuffle_f64x2(t[4 * i + odd], t[4 * i + 2 + odd], 0x88);      // blocks 0, 2
      u[4 * i + 2 * odd + 1] = _mm512_shuffle_f64x2(t[4 * i + odd], t[4 * i + 2 + odd], 0xdd);  // blocks 1, 3
    }
  // u[0]: columns 0 | 4 of rows 0-3, u[1]: 2 | 6, u[2]: 1 | 5, u[3]: 3 | 7; u[4..8) rows 4-7.
  constexpr int first[4] = {0, 2, 1, 3};  // the u holding columns j and j + 4, j = 0..3
  for (int j = 0; j < 4; ++j) {
    c[j] = _mm512_shuffle_f64x2(u[first[j]], u[4 + first[j]], 0x88);
    c[j + 4] = _mm512_shuffle_f64x2(u[first[j]], u[4 + first[j]], 0xdd);
  }
}
#endif

// The end records of W consecutive slots, the layout of SlotOutputs::ends: slot i's at
// e + 16 i, end a's [F, T_a, 0, 0] then end b's [−F, T_b, 0, 0] (−F exact: a sign flip); lanes
// outside `keep` are not written. With AVX-512 two 8 × 8 transposes in registers and one 64-byte
// store per record.
template <class V>
[[gnu::always_inline]] inline void store_end_records(double* __restrict e, const Vec3Lanes<V>& f, const Vec3Lanes<V>& ta,
                                                     const Vec3Lanes<V>& tb, const typename V::mask_type& keep) {
#if defined(__AVX512F__)
  if constexpr (std::is_same_v<V, stdx::native_simd<double>> && V::size() == 8) {
    const __m512d zero = _mm512_setzero_pd(), minus = _mm512_set1_pd(-0.0);
    const __m512d fx = static_cast<__m512d>(f.x), fy = static_cast<__m512d>(f.y), fz = static_cast<__m512d>(f.z);
    const __m512d rows_a[8] = {fx, fy, fz, static_cast<__m512d>(ta.x), static_cast<__m512d>(ta.y), static_cast<__m512d>(ta.z), zero, zero};
    const __m512d rows_b[8] = {_mm512_xor_pd(fx, minus), _mm512_xor_pd(fy, minus), _mm512_xor_pd(fz, minus),
                               static_cast<__m512d>(tb.x), static_cast<__m512d>(tb.y), static_cast<__m512d>(tb.z), zero, zero};
    __m512d rec_a[8], rec_b[8];
    transpose_8x8(rows_a, rec_a);
    transpose_8x8(rows_b, rec_b);
    for (int i = 0; i < 8; ++i) {
      const auto whole = static_cast<__mmask8>(keep[i] ? 0xff : 0);
      _mm512_mask_storeu_pd(e + 16 * i, whole, rec_a[i]);
      _mm512_mask_storeu_pd(e + 16 * i + 8, whole, rec_b[i]);
    }
    return;
  }
#endif
  for (std::size_t i = 0; i < V::size(); ++i) {
    if (!keep[i]) continue;
    const double both[16] = {f.x[i], f.y[i], f.z[i], ta.x[i], ta.y[i], ta.z[i], 0, 0, -f.x[i], -f.y[i], -f.z[i], tb.x[i], tb.y[i], tb.z[i], 0, 0};
    for (int j = 0; j < 16; ++j) e[16 * i + j] = both[j];
  }
}

// The particle arrays a contact reads (the SoA state of state/particles.hpp): position,
// velocity, angular velocity. Not the orientation: the pointers live in the lab frame.
struct ParticleFields {
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz;
};

template <class V>
struct ParticleLanes {
  Vec3Lanes<V> x, v, w;
};

// a[index[0..W)]: with AVX-512 one `vgatherdpd`, otherwise lane by lane. The lanes read the
// SoA arrays directly: the 128-byte records packed each step that they read before cost more to
// write than they saved (bench/RESULTS.md, session 16). Unlike the table lookups of `gather`
// above, the 9 loads of a particle share one index vector, and here the gathers win: lane by
// lane the step ran at 0.95× on the Intel VM (session 16).
template <class V>
[[gnu::always_inline]] inline V load_lanes(const double* __restrict a, const std::int32_t* __restrict index) {
#if defined(__AVX512F__)
  if constexpr (std::is_same_v<V, stdx::native_simd<double>> && V::size() == 8)
    return V(_mm512_i32gather_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(index)), a, 8));
#endif
  return V([&](auto i) { return a[index[i]]; });
}

// The particles index[0..W).
template <class V>
[[gnu::always_inline]] inline ParticleLanes<V> load_particles(const ParticleFields& f, const std::int32_t* __restrict index) {
  const auto field = [&](const double* a) { return load_lanes<V>(a, index); };
  return {{field(f.x), field(f.y), field(f.z)}, {field(f.vx), field(f.vy), field(f.vz)}, {field(f.wx), field(f.wy), field(f.wz)}};
}

// The positions alone of the particles index[0..W) (the contact detection's loads).
template <class V>
[[gnu::always_inline]] inline Vec3Lanes<V> load_positions(const ParticleFields& f, const std::int32_t* __restrict index) {
  return {load_lanes<V>(f.x, index), load_lanes<V>(f.y, index), load_lanes<V>(f.z, index)};
}

}  // namespace dustdem::lanes
