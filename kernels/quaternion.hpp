#pragma once
// Orientation quaternions, PHYSICS §4.2: q maps body -> lab, dq/dt = ½ ω ⊗ q (lab ω).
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

// PHYSICS §4.2: rotate q by the lab angular velocity ω over dt (exact axis-angle step).
inline Quat rotate_by(Quat q, Vec3 omega, double dt) {
  const double wn = norm(omega);
  const double theta = wn * dt;
  if (theta == 0.0) return q;
  const double s = std::sin(0.5 * theta) / wn;
  const Quat dq{std::cos(0.5 * theta), omega.x * s, omega.y * s, omega.z * s};
  return normalized(multiply(dq, q));
}

// PHYSICS §4.2 rotation matrix of q = (w, x, y, z).
constexpr Mat3 rotation_matrix(Quat q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  return Mat3{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
               2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
               2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
}

}  // namespace dustdem
