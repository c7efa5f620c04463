#include "engine/contact_lifecycle.hpp"

#include <utility>

namespace dustdem {

double create_contact(const Particles& p, ContactMap& c, const Domain& dom, std::int32_t ia, std::int32_t ib) {
  if (p.id[ia] > p.id[ib]) std::swap(ia, ib);  // slot end a holds the smaller id
  const Vec3 r = dom.separation(p, ia, ib);
  const Vec3 n_c = normalized(r);
  // MODEL §4.1: n_a = −n_c, n_b = +n_c (then turned with the particles); φ = 0; n_prev = n_c.
  c.insert(pair_key(p.id[ia], p.id[ib]), ia, ib, -n_c, n_c, 0.0, n_c);
  return norm(r);
}

void form_contacts(const std::vector<CandidatePair>& pairs, const Particles& p, ContactMap& c, const Domain& dom,
                   const JkrNormalLaw& law, Dissipation& lost, std::int32_t owned) {
  for (const auto& pr : pairs) {
    const double d = create_contact(p, c, dom, pr.a, pr.b);
    if (c.a.back() < owned) lost.snap_in -= law.potential_at(d);  // the potential jumps from 0 to U_N(x) (MODEL §2, §10.7)
  }
}

void remove_broken_contacts(const ContactLaw& law, const Particles& p, ContactMap& c, SlotOutputs& out, const Domain& dom,
                            VerletCandidates& candidates, Dissipation& lost, std::int32_t owned) {
  const auto& sp = law.springs;
  for (std::int64_t k = static_cast<std::int64_t>(c.size()) - 1; k >= 0; --k) {
    if (!out.broken[k]) continue;
    const std::int32_t a = c.a[k], b = c.b[k];
    // MODEL §2: U_N(x_break) and the spring energies are dissipated with the contact.
    const SlotGeometry g = slot_geometry(p, c, dom, static_cast<std::size_t>(k));
    const Vec3 n_c = normalized(g.r);
    if (a < owned)
      lost.breaking += law.normal.potential_at_break() +
                     tangential::rolling_energy(sp, tangential::rolling_displacement(sp, g.n_a, g.n_b)) +
                     tangential::sliding_energy(sp, tangential::sliding_displacement(sp, g.n_a, g.n_b, n_c)) +
                     tangential::twisting_energy(sp, c.phi[k]);
    candidates.add({a, b});
    c.erase(static_cast<std::size_t>(k));
    out.erase(static_cast<std::size_t>(k));
  }
}

}  // namespace dustdem
