#pragma once
// Rotations as quaternions, MODEL §4.2: q maps body -> lab, dq/dt = ½ ω ⊗ q (lab ω). The
// engine keeps no orientation per particle: it turns each contact pointer by its particle's
// step rotation (turn_pointer); the generator rotates clusters with rotation_matrix.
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

// The half-angle series of one step's rotation, x = |ω|dt/2 and h2 = x² < 1e-2 (|ω|dt < 0.2
// rad): cos x and sin x / x, exact to double precision there (first omitted terms x¹⁰/10! <
// 3e-17 and x¹⁰/11! < 3e-18 at x = 0.1). Templates, so the contact lanes (T = a vector of
// doubles) evaluate the very operations the scalar code does. The coefficients multiply by
// reciprocals rounded once at compile time: divisions cost the vector loops their divider.
inline constexpr double kSmallHalfAngle2 = 1e-2;
template <class T>
[[gnu::always_inline]] inline T half_angle_cos(const T& h2) {
  return 1.0 - h2 * 0.5 * (1.0 - h2 * (1.0 / 12) * (1.0 - h2 * (1.0 / 30) * (1.0 - h2 * (1.0 / 56))));
}
template <class T>
[[gnu::always_inline]] inline T half_angle_sinc(const T& h2) {
  return 1.0 - h2 * (1.0 / 6) * (1.0 - h2 * (1.0 / 20) * (1.0 - h2 * (1.0 / 42) * (1.0 - h2 * (1.0 / 72))));
}

// MODEL §4.2: the rotation Δq = (cos(θ/2), k sin(θ/2)) of one step, θ = |ω|dt about k = ω/|ω|,
// from sin and cos at any angle, and from the series above where h2 = ¼|ω|²dt² < 1e-2 (every
// step of a compression, even for rattling particles). The two agree to 4e-16 below 0.2 rad
// (test_tangential.cpp), so the choice changes only the speed.
inline Quat exact_step_rotation(Vec3 omega, double dt) {
  const double wn = std::sqrt(dot(omega, omega)), half = 0.5 * wn * dt;
  const double s = std::sin(half) / wn;
  return {std::cos(half), omega.x * s, omega.y * s, omega.z * s};
}
inline Quat step_rotation(Vec3 omega, double dt) {
  const double h2 = 0.25 * dot(omega, omega) * dt * dt;
  if (!(h2 < kSmallHalfAngle2)) return exact_step_rotation(omega, dt);
  const double s_over_w = 0.5 * dt * half_angle_sinc(h2);
  return {half_angle_cos(h2), omega.x * s_over_w, omega.y * s_over_w, omega.z * s_over_w};
}

// R(q) v for a unit quaternion, without forming the matrix: t = 2 q⃗ × v, v' = v + w t + q⃗ × t.
[[gnu::always_inline]] constexpr Vec3 rotate_vector(Quat q, Vec3 v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = 2.0 * cross(u, v);
  return v + q.w * t + cross(u, t);
}

// MODEL §4.1: a lab-frame contact pointer n turned with its particle through one step, by the
// step's rotation Δq, then renormalized by one Newton step for 1/|n| so that |n| − 1 stays
// round-off over 10⁸ steps. A pointer turned so each step stays R(q) b for the b it had at
// creation, q being the orientation integrated by q ← normalize(Δq ⊗ q). dt = 0 leaves the
// direction as it is (a contact made in this step, a refresh). lanes::turn_pointer repeats
// these operations for lanes that take the series. (The renormalization applies at Δt = 0
// too: it may change a pointer's last bit, the same on every run.)
inline Vec3 turn_pointer(Vec3 n, Vec3 omega, double dt) {
  const Vec3 m = rotate_vector(step_rotation(omega, dt), n);
  return (1.5 - 0.5 * dot(m, m)) * m;
}

// MODEL §4.2 rotation matrix of q = (w, x, y, z).
constexpr Mat3 rotation_matrix(Quat q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  return Mat3{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
               2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
               2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
}

}  // namespace dustdem
