#pragma once
// Orientation quaternions, MODEL §4.2: q maps body -> lab, dq/dt = ½ ω ⊗ q (lab ω).
#include "vec3.hpp"

namespace dustdem {

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};

constexpr Quat multiply(Quat a, Quat b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline Quat normalized(Quat q) {
  const double s = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}

// Rotation by a small angle (half-angle² h2 = ¼|ω|²dt² < 1e-2, i.e. |ω|dt < 0.2 rad: every
// step of a compression, even for rattling particles): sin and cos from their series, exact
// to double precision there (first omitted terms x¹⁰/10! < 3e-17 and x¹⁰/11! < 3e-18 at
// x = 0.1), and the renormalization as one Newton step for 1/|q| (|q| − 1 is round-off).
// Branch-free, so particle loops vectorize.
[[gnu::always_inline]] inline Quat rotate_small(Quat q, Vec3 omega, double dt) {
  const double h2 = 0.25 * dot(omega, omega) * dt * dt;
  const double c = 1.0 - h2 / 2.0 * (1.0 - h2 / 12.0 * (1.0 - h2 / 30.0 * (1.0 - h2 / 56.0)));
  const double s_over_w = 0.5 * dt * (1.0 - h2 / 6.0 * (1.0 - h2 / 20.0 * (1.0 - h2 / 42.0 * (1.0 - h2 / 72.0))));
  const Quat r = multiply({c, omega.x * s_over_w, omega.y * s_over_w, omega.z * s_over_w}, q);
  const double f = 1.5 - 0.5 * (r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
  return {r.w * f, r.x * f, r.y * f, r.z * f};
}

inline bool is_small_rotation(double omega2, double dt) { return 0.25 * omega2 * dt * dt < 1e-2; }

// MODEL §4.2: rotate q by the lab angular velocity ω over dt (exact axis-angle step).
inline Quat rotate_by(Quat q, Vec3 omega, double dt) {
  const double w2 = dot(omega, omega);
  if (is_small_rotation(w2, dt)) return rotate_small(q, omega, dt);
  const double wn = std::sqrt(w2), half = 0.5 * wn * dt;
  const double s = std::sin(half) / wn;
  return normalized(multiply({std::cos(half), omega.x * s, omega.y * s, omega.z * s}, q));
}

// R(q) v for a unit quaternion, without forming the matrix: t = 2 q⃗ × v, v' = v + w t + q⃗ × t.
[[gnu::always_inline]] constexpr Vec3 rotate_vector(Quat q, Vec3 v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = 2.0 * cross(u, v);
  return v + q.w * t + cross(u, t);
}
// R(q)ᵀ v = R(q*) v.
[[gnu::always_inline]] constexpr Vec3 rotate_vector_inverse(Quat q, Vec3 v) { return rotate_vector({q.w, -q.x, -q.y, -q.z}, v); }

// MODEL §4.2 rotation matrix of q = (w, x, y, z).
constexpr Mat3 rotation_matrix(Quat q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  return Mat3{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
               2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
               2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
}

}  // namespace dustdem
