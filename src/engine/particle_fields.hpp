#pragma once
// The particle arrays as the contact lanes read them, by particle index: the contact pass and
// the contact detection (kernels/simd_lanes.hpp, load_particles and load_positions).
#include "simd_lanes.hpp"
#include "state/particles.hpp"

namespace dustdem {

inline lanes::ParticleFields particle_fields(const Particles& p) {
  return {.x = p.x.data(),   .y = p.y.data(),   .z = p.z.data(),   .vx = p.vx.data(), .vy = p.vy.data(),
          .vz = p.vz.data(), .wx = p.wx.data(), .wy = p.wy.data(), .wz = p.wz.data()};
}

}  // namespace dustdem
