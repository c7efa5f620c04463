#include "run/snapshot_content.hpp"

namespace dustdem {

SnapshotData snapshot_of(const Simulation& sim, const std::string& program_version) {
  // Under mpirun: collective, the whole state by id on rank 0 (which writes it), empty elsewhere.
  const Particles p = sim.whole_particles(false);
  const Material& m = sim.config().material;
  const std::size_t n = p.size();
  SnapshotData s;
  s.step = sim.step_count();
  s.t = sim.time();
  s.t_tc = sim.time() / m.tc;
  s.L = sim.box_length();
  s.phi = sim.filling_factor();
  s.n = static_cast<std::int64_t>(n);
  s.r1 = m.r1;
  s.Fc = m.Fc;
  s.delta0 = m.delta0;
  s.c0 = m.c0;
  s.E_kin_box = sim.kinetic_energy();
  s.E_kin_peculiar = sim.peculiar_kinetic_energy();
  s.material_name = m.in.name;
  s.program_version = program_version;
  s.id = p.id;
  s.position.resize(3 * n);
  s.velocity.resize(3 * n);
  s.angular_velocity.resize(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    s.position[3 * k] = p.x[k]; s.position[3 * k + 1] = p.y[k]; s.position[3 * k + 2] = p.z[k];
    s.velocity[3 * k] = p.vx[k]; s.velocity[3 * k + 1] = p.vy[k]; s.velocity[3 * k + 2] = p.vz[k];
    s.angular_velocity[3 * k] = p.wx[k]; s.angular_velocity[3 * k + 1] = p.wy[k]; s.angular_velocity[3 * k + 2] = p.wz[k];
  }
  for (const auto& r : sim.contact_records()) {
    s.contact_ids.insert(s.contact_ids.end(), {r.id_a, r.id_b});
    s.x.push_back(r.x); s.F_jkr.push_back(r.F_jkr); s.F_damp.push_back(r.F_damp); s.d.push_back(r.d); s.phi_twist.push_back(r.phi);
    s.xi.insert(s.xi.end(), {r.xi.x, r.xi.y, r.xi.z});
    s.zeta.insert(s.zeta.end(), {r.zeta.x, r.zeta.y, r.zeta.z});
  }
  return s;
}

}  // namespace dustdem
