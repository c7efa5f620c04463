#pragma once
// The vocabulary of the vectorised contact kernel: W contacts at a time ("lanes") as values of
// GCC's std::experimental::simd. The width is the build's: 8 doubles with AVX-512, 4 with AVX2,
// 2 with the portable SSE2 baseline; the same source serves every width, and the scalar kernel
// (contact_kernel.hpp) stays the reference it is tested against (tests/test_simd_kernel.cpp).
#include <cstddef>
#include <cstdint>
#include <type_traits>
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

// V of base[index[i]], lane by lane: the compiler emits scalar loads and inserts, measured
// faster on this machine (AMD EPYC, AVX-512) than one vgatherdpd: contact forces 19 vs
// 23 ns per particle-step on the 2^14 start of compression (bench/RESULTS.md, session 5).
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

// The particle fields a contact reads, packed per particle into one 128-byte record (two
// cache lines, 64-byte aligned) so a lane loads its particle with two vector loads instead of
// 13 scattered ones: position, velocity, angular velocity, orientation (src/engine/packed_particles.hpp).
inline constexpr int kPackedStride = 16;
enum PackedField : int { kPx, kPy, kPz, kVx, kVy, kVz, kWx, kWy, kWz, kQw, kQx, kQy, kQz, kPackedFields };
static_assert(kPackedFields <= kPackedStride);

template <class V>
struct ParticleLanes {
  Vec3Lanes<V> x, v, w;
  QuatLanes<V> q;
};

#if defined(__AVX512F__)
// Rows r[0..7] → columns r[0..7] (8×8 doubles): 8 unpacks and 16 128-bit lane shuffles.
[[gnu::always_inline]] inline void transpose8(__m512d r[8]) {
  __m512d t[8], u[8];
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm512_unpacklo_pd(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_pd(r[2 * i], r[2 * i + 1]);
  }
  u[0] = _mm512_shuffle_f64x2(t[0], t[2], 0x88);
  u[1] = _mm512_shuffle_f64x2(t[0], t[2], 0xDD);
  u[2] = _mm512_shuffle_f64x2(t[1], t[3], 0x88);
  u[3] = _mm512_shuffle_f64x2(t[1], t[3], 0xDD);
  u[4] = _mm512_shuffle_f64x2(t[4], t[6], 0x88);
  u[5] = _mm512_shuffle_f64x2(t[4], t[6], 0xDD);
  u[6] = _mm512_shuffle_f64x2(t[5], t[7], 0x88);
  u[7] = _mm512_shuffle_f64x2(t[5], t[7], 0xDD);
  r[0] = _mm512_shuffle_f64x2(u[0], u[4], 0x88);
  r[4] = _mm512_shuffle_f64x2(u[0], u[4], 0xDD);
  r[1] = _mm512_shuffle_f64x2(u[2], u[6], 0x88);
  r[5] = _mm512_shuffle_f64x2(u[2], u[6], 0xDD);
  r[2] = _mm512_shuffle_f64x2(u[1], u[5], 0x88);
  r[6] = _mm512_shuffle_f64x2(u[1], u[5], 0xDD);
  r[3] = _mm512_shuffle_f64x2(u[3], u[7], 0x88);
  r[7] = _mm512_shuffle_f64x2(u[3], u[7], 0xDD);
}
#endif

// Field f of the records index[0..W), lane by lane.
template <class V>
[[gnu::always_inline]] inline V load_field(const double* __restrict packed, const std::int32_t* __restrict index, int f) {
  return V([&](auto i) { return packed[static_cast<std::ptrdiff_t>(index[i]) * kPackedStride + f]; });
}

// The particles index[0..W) from the packed records.
template <class V>
[[gnu::always_inline]] inline ParticleLanes<V> load_particles(const double* __restrict packed, const std::int32_t* __restrict index) {
#if defined(__AVX512F__)
  if constexpr (std::is_same_v<V, stdx::native_simd<double>> && V::size() == 8) {
    __m512d lo[8], hi[8];
    for (int i = 0; i < 8; ++i) {
      const double* rec = packed + static_cast<std::ptrdiff_t>(index[i]) * kPackedStride;
      lo[i] = _mm512_load_pd(rec);
      hi[i] = _mm512_load_pd(rec + 8);
    }
    transpose8(lo);
    transpose8(hi);
    return {{V(lo[kPx]), V(lo[kPy]), V(lo[kPz])}, {V(lo[kVx]), V(lo[kVy]), V(lo[kVz])},
            {V(lo[kWx]), V(lo[kWy]), V(hi[kWz - 8])}, {V(hi[kQw - 8]), V(hi[kQx - 8]), V(hi[kQy - 8]), V(hi[kQz - 8])}};
  }
#endif
  const auto field = [&](int f) { return load_field<V>(packed, index, f); };
  return {{field(kPx), field(kPy), field(kPz)}, {field(kVx), field(kVy), field(kVz)},
          {field(kWx), field(kWy), field(kWz)}, {field(kQw), field(kQx), field(kQy), field(kQz)}};
}

// The positions alone of the particles index[0..W) from the packed records, lane by lane
// (the contact detection's loads: 3 of a record's fields).
template <class V>
[[gnu::always_inline]] inline Vec3Lanes<V> load_positions(const double* __restrict packed, const std::int32_t* __restrict index) {
  return {load_field<V>(packed, index, kPx), load_field<V>(packed, index, kPy), load_field<V>(packed, index, kPz)};
}

}  // namespace dustdem::lanes
