#pragma once
// Contacts come and go: creation with the MODEL §4.1 pointers, removal of broken contacts,
// and the energy ledger of both (MODEL §2, §10.7): a new contact jumps from U = 0 to U_N(x)
// (the snap-in term), a broken one takes U_N(x_break) and its spring energies with it.
#include <cstdint>
#include <limits>
#include <vector>

#include "contact_kernel.hpp"
#include "engine/domain.hpp"
#include "engine/verlet_candidates.hpp"
#include "state/contact_map.hpp"
#include "state/engine_state.hpp"
#include "state/particles.hpp"
#include "state/slot_outputs.hpp"

namespace dustdem {

// Creates the contact of particles ia, ib (end a: the smaller id): lab-frame pointers
// n_a = −n_c, n_b = +n_c (turned with the particles from the next step on), φ = 0,
// n_prev = n_c. Returns the centre distance [m].
double create_contact(const Particles& p, ContactMap& c, const Domain& dom, std::int32_t ia, std::int32_t ib);

// Creates a contact for every pair (in order) and books each one's snap-in energy.
// Energies are booked only for contacts whose end a (the smaller id) has an index < `owned`
// (under a domain decomposition: the rank that owns end a books the contact).
void form_contacts(const std::vector<CandidatePair>& pairs, const Particles& p, ContactMap& c, const Domain& dom,
                   const JkrNormalLaw& law, Dissipation& lost, std::int32_t owned = std::numeric_limits<std::int32_t>::max());

// Removes the slots marked broken (from the last slot down), books U_N(x_break) and the
// springs' energies as dissipated, and returns their pairs to the candidate list.
void remove_broken_contacts(const ContactLaw& law, const Particles& p, ContactMap& c, SlotOutputs& out, const Domain& dom,
                            VerletCandidates& candidates, Dissipation& lost,
                            std::int32_t owned = std::numeric_limits<std::int32_t>::max());

// Lab-frame geometry of a contact slot: the pair vector and both contact pointers.
struct SlotGeometry {
  Vec3 r;         // x_a − x_b, minimum image
  Vec3 n_a, n_b;  // lab-frame contact pointers
};
inline SlotGeometry slot_geometry(const Particles& p, const ContactMap& c, const Domain& dom, std::size_t k) {
  const std::int32_t a = c.a[k], b = c.b[k];
  return {dom.separation(p, a, b), {c.pax[k], c.pay[k], c.paz[k]}, {c.pbx[k], c.pby[k], c.pbz[k]}};
}

}  // namespace dustdem
