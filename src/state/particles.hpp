#pragma once
// Particle state as structure-of-arrays with a stable id (DESIGN example 3). Storage order
// changes at Morton re-sorts; `id` never does.
#include <cstdint>
#include <vector>

#include "util/field_table.hpp"
#include "util/staggered_allocator.hpp"

namespace dustdem {

struct Particles {
  DoubleArray x, y, z;           // position [m], inside the box
  DoubleArray vx, vy, vz;        // velocity [m/s] (box frame, MODEL §6)
  DoubleArray wx, wy, wz;        // angular velocity [rad/s], lab frame (no orientation is kept:
                                 // the contact pointers turn with ω in the lab frame, MODEL §4.1)
  DoubleArray fx, fy, fz;        // force [N]
  DoubleArray tx, ty, tz;        // torque [N m]
  std::vector<std::int64_t> id;          // stable id = row in the aggregate file

  std::size_t size() const { return id.size(); }
  // n particles at rest, with ids 0 … n−1.
  void resize(std::size_t n);
  // new[k] = old[order[k]] for every array.
  void permute(const std::vector<std::int64_t>& order);
};

using ParticleField = Field<Particles, DoubleArray>;

// Every floating-point field of a particle (the id is kept apart: it is an integer).
inline constexpr ParticleField kParticleFields[] = {
    {"x", "m", &Particles::x},          {"y", "m", &Particles::y},          {"z", "m", &Particles::z},
    {"vx", "m/s", &Particles::vx},      {"vy", "m/s", &Particles::vy},      {"vz", "m/s", &Particles::vz},
    {"wx", "rad/s", &Particles::wx},    {"wy", "rad/s", &Particles::wy},    {"wz", "rad/s", &Particles::wz},
    {"fx", "N", &Particles::fx},        {"fy", "N", &Particles::fy},        {"fz", "N", &Particles::fz},
    {"tx", "N m", &Particles::tx},      {"ty", "N m", &Particles::ty},      {"tz", "N m", &Particles::tz},
};

}  // namespace dustdem
