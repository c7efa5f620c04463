#pragma once
// Small engine set-ups shared by the engine tests.
#include <string>
#include <vector>

#include "util/json_reader.hpp"
#include "engine/simulation.hpp"

namespace fixtures {

using namespace dustdem;

inline SimulationConfig open_space(double dt_tc = 0.1, double kn = 0.0) {
  SimulationConfig c;
  c.dt_tc = dt_tc;
  c.kn = kn;
  c.cv = 0;
  c.box_length = 1e-4;  // 1000 r1: open space for a few particles
  return c;
}

// Storage index of the particle with stable id `id`.
inline std::size_t index_of(const Simulation& s, std::int64_t id) {
  const auto& ids = s.particles().id;
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (ids[k] == id) return k;
  throw std::runtime_error("no particle with that id");
}

inline Vec3 position(const Simulation& s, std::int64_t id) {
  const auto k = index_of(s, id);
  return {s.particles().x[k], s.particles().y[k], s.particles().z[k]};
}
inline Vec3 velocity(const Simulation& s, std::int64_t id) {
  const auto k = index_of(s, id);
  return {s.particles().vx[k], s.particles().vy[k], s.particles().vz[k]};
}
inline void set_velocity(Simulation& s, std::int64_t id, Vec3 v, Vec3 w = {}) {
  const auto k = index_of(s, id);
  auto& p = s.particles_mutable();
  p.vx[k] = v.x; p.vy[k] = v.y; p.vz[k] = v.z;
  p.wx[k] = w.x; p.wy[k] = w.y; p.wz[k] = w.z;
}

inline Vec3 vec(const mini_json::Value& v) { return {v[0].num(), v[1].num(), v[2].num()}; }

// The independent reference trajectory of MODEL §10.7 (a copy of the physics reference's test data),
// kept in the repository so the tests need nothing outside it.
inline mini_json::Value chain4() { return mini_json::read_file(std::string(DUSTDEM_TEST_DATA) + "/chain4_elastic.json"); }

// The bent 4-sphere chain of testdata/chain4_elastic.json, initial velocities and spins set.
inline Simulation chain4_simulation(const mini_json::Value& ref, SimulationConfig cfg) {
  const auto& init = ref["initial"];
  std::vector<Vec3> x;
  for (std::size_t k = 0; k < init["x"].size(); ++k) x.push_back(vec(init["x"][k]));
  std::vector<Bond> bonds;
  for (std::size_t k = 0; k < init["contacts"].size(); ++k)
    bonds.push_back({static_cast<std::int64_t>(init["contacts"][k]["i"].num()), static_cast<std::int64_t>(init["contacts"][k]["j"].num())});
  Simulation sim(cfg, x, bonds);
  for (std::size_t k = 0; k < x.size(); ++k)
    set_velocity(sim, static_cast<std::int64_t>(k), vec(init["v"][k]), vec(init["omega"][k]));
  sim.refresh_forces();
  return sim;
}

}  // namespace fixtures
