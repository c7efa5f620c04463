#pragma once
// Minimal 3-vector for the contact kernels: plain doubles, constexpr, inlinable,
// no dependencies, so the same code serves scalar, SIMD and test paths.
#include <cmath>
#include <type_traits>

namespace dustdem {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
constexpr Vec3& operator+=(Vec3& a, Vec3 b) { a.x += b.x; a.y += b.y; a.z += b.z; return a; }
constexpr Vec3& operator-=(Vec3& a, Vec3 b) { a.x -= b.x; a.y -= b.y; a.z -= b.z; return a; }
// a b + c, fused (one rounding) where the CPU has FMA. dot() spells its fusing out so the scalar
// and the vector kernel (kernels/simd_lanes.hpp) round it alike: the centre distance feeds
// x = (2r1 − d)/δ0, and y(x) has a square-root singularity at x_break that turns one ulp of d
// into 1e-9 of the force there.
constexpr double mul_add(double a, double b, double c) {
#if defined(__FMA__)
#if defined(__clang__)
  if (std::is_constant_evaluated()) return a * b + c;  // clang cannot fold __builtin_fma (the fuzz builds)
#endif
  return __builtin_fma(a, b, c);
#else
  return a * b + c;
#endif
}
constexpr double dot(Vec3 a, Vec3 b) { return mul_add(a.z, b.z, mul_add(a.y, b.y, a.x * b.x)); }
constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(Vec3 a) { return (1.0 / norm(a)) * a; }

// Row-major 3x3 rotation matrix (body -> lab).
struct Mat3 {
  double m[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
};
constexpr Vec3 apply(const Mat3& r, Vec3 b) {
  return {r.m[0] * b.x + r.m[1] * b.y + r.m[2] * b.z,
          r.m[3] * b.x + r.m[4] * b.y + r.m[5] * b.z,
          r.m[6] * b.x + r.m[7] * b.y + r.m[8] * b.z};
}
constexpr Vec3 apply_transpose(const Mat3& r, Vec3 a) {
  return {r.m[0] * a.x + r.m[3] * a.y + r.m[6] * a.z,
          r.m[1] * a.x + r.m[4] * a.y + r.m[7] * a.z,
          r.m[2] * a.x + r.m[5] * a.y + r.m[8] * a.z};
}

}  // namespace dustdem
