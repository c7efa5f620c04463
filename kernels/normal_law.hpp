#pragma once
// The normal contact law as a small policy type (HOOMD's evaluator idea): everything the
// engine asks of a normal law — when a contact forms, when it breaks, its force and its
// potential — in one place. The contact kernel and the energy ledger (snap-in, breaking,
// stored energy) call it; nothing else knows the law. A second law is a second type with the
// same members, chosen once at set-up (docs/ARCHITECTURE.md, "Add a normal law").
#include "jkr.hpp"

namespace dustdem {

// JKR with hysteresis (MODEL §2): forms at d ≤ 2r1 (x ≥ 0), holds down to x_break < 0.
struct JkrNormalLaw {
  double two_r1 = 0;      // contact forms at d ≤ 2r1
  double delta0 = 0;      // δ0 [m]
  double inv_delta0 = 0;  // 1/δ0, for the kernel's x = (2r1 − d)/δ0
  double Fc = 0;          // F_c [N]
  const jkr::YTable* table = nullptr;

  // A pair at squared distance d² becomes a contact (MODEL §2: d ≤ 2r1).
  // For a double, or for W lanes of them (a mask; the contact detection's lanes).
  template <class D2>
  [[gnu::always_inline]] auto forms(const D2& d2) const { return d2 <= two_r1 * two_r1; }
  // An existing contact at compression x breaks (MODEL §2: below x_break).
  [[gnu::always_inline]] static bool breaks(double x) { return x < jkr::x_break; }
  // x = δ/δ0 of a contact at distance d (the kernel's form: a multiply, not a divide).
  [[gnu::always_inline]] double compression(double d) const { return (two_r1 - d) * inv_delta0; }
  // Normal force [N], + repulsive, at x ≥ x_break.
  [[gnu::always_inline]] double force(double x) const { return Fc * table->z(x); }
  // Potential [J], zero at a = 0 (dU/dδ = F), at x ≥ x_break.
  double potential(double x) const { return jkr::potential_of_y(table->y(x)) * Fc * delta0; }
  // Potential at distance d [J]; x by division, as the ledger has always computed it (the
  // kernel's x differs from it by at most an ulp).
  double potential_at(double d) const { return potential((two_r1 - d) / delta0); }
  // Potential the contact holds when it breaks [J].
  double potential_at_break() const { return jkr::potential_of_y(jkr::y_break) * Fc * delta0; }
};

}  // namespace dustdem
