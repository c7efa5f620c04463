#pragma once
// The leapfrog of MODEL §5: both half kicks, the drift with the wrap of MODEL §6.3 and the
// blow-up check. Knows the particles and the box edge,
// nothing of contacts.
#include <cstdint>
#include <functional>

#include "engine/domain.hpp"
#include "state/particles.hpp"
#include "vec3.hpp"

namespace dustdem {

// Per-axis sums after the second kick: Σ v_c², Σ x_c v_c, Σ x_c², Σ v_c, Σ x_c.
struct KickSums {
  Vec3 vv, xv, xx, v, x;
  KickSums& operator+=(const KickSums& o);
};

class Integrator {
 public:
  Integrator() = default;
  Integrator(double dt, double mass, double inertia, double r1) : dt_(dt), m_(mass), I_(inertia), r1_(r1) {}
  double dt() const { return dt_; }

  // Steps 1-3: v, ω += Δt/2 (F/m, T/I); x += Δt v; wrap into the box of edge L_new (velocity
  // converted with L̇_new). Throws if a particle moves more than r1 or the state is not finite
  // (`step` names the step in the message). Returns max |v| Δt.
  double kick_drift_wrap(Particles& p, const Domain& dom, double L_new, double Ldot_new, std::int64_t step) const;
  // Step 7: v, ω += Δt/2 (F/m, T/I), with the sums the kinetic diagnostics need.
  // Particles [0, n) only (under a domain decomposition: the own ones; ghosts are sent).
  // `forces_of(begin, end)`, if given, first fills F and T of the block's particles: the
  // gather fused with the kick, so each block's forces are still in L1 when it is kicked.
  using BlockForces = std::function<void(std::int64_t begin, std::int64_t end)>;
  KickSums second_kick(Particles& p, const Domain& dom, std::size_t n, const BlockForces& forces_of = {}) const;

 private:
  double dt_ = 0, m_ = 1, I_ = 1, r1_ = 0;
};

}  // namespace dustdem
