#pragma once
// What the outputs read off the state, none of it on the hot path: the stored energies of the
// ledger (MODEL §10.7), the peculiar kinetic energy of the pressure (MODEL §7), contact
// records (MODEL §8), momenta.
#include <cstdint>
#include <limits>
#include <vector>

#include "contact_kernel.hpp"
#include "engine/domain.hpp"
#include "engine/integrator.hpp"
#include "state/contact_map.hpp"
#include "state/particles.hpp"
#include "state/slot_outputs.hpp"

namespace dustdem {

struct Energies {
  double kinetic = 0, rotational = 0, normal = 0, roll = 0, slide = 0, twist = 0;
  double total() const { return kinetic + rotational + normal + roll + slide + twist; }
};

// One contact as the outputs see it (MODEL §8): ids, state and forces of the last evaluation.
struct ContactRecord {
  std::int64_t id_a, id_b;
  double x, F_jkr, F_damp, d, phi;
  Vec3 xi, zeta;  // rolling and sliding displacements [m]
};

// Σ |v − u(x)|² with u the per-axis least-squares linear flow, from the kick's sums.
double peculiar_v2(const KickSums& s, std::size_t n);
// Over particles [0, owned) and the contacts whose end a is one of them (all by default).
Energies stored_energies(const ContactLaw& law, double mass, double inertia, const Particles& p, const ContactMap& c,
                         const Domain& dom, std::int32_t owned = std::numeric_limits<std::int32_t>::max());
std::vector<ContactRecord> contact_records(const ContactLaw& law, const Particles& p, const ContactMap& c, const SlotOutputs& out,
                                           const Domain& dom);
Vec3 linear_momentum(double mass, const Particles& p);
Vec3 angular_momentum(double mass, double inertia, const Particles& p);  // Σ (m x × v + I ω), open space only

}  // namespace dustdem
