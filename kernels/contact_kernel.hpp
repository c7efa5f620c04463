#pragma once
// One contact, one step: JKR + damping along n_c, twisting update, inelastic pointer
// corrections and the three springs (MODEL §2-§4, in the order of §5 steps 5-6).
// Pure function of explicit inputs; the engine's loop gathers inputs from the SoA arrays.
#include "damping.hpp"
#include "normal_law.hpp"
#include "quaternion.hpp"
#include "tangential.hpp"
#include "vec3.hpp"

namespace dustdem {

// The whole contact model: a normal law (a policy type, see normal_law.hpp), the damping and
// the three springs.
template <class NormalLaw>
struct ContactModel {
  NormalLaw normal;
  double damping = 0;       // k_n m / t_c [kg/s]
  double dt = 0;
  tangential::Params springs;
  bool inelastic = true;    // MODEL §4.5 limits on (off only for conservation tests)
};
using ContactLaw = ContactModel<JkrNormalLaw>;

struct ContactInput {
  Vec3 r;          // x_a − x_b − s L (minimum image) [m]
  Vec3 v;          // v_a − v_b − s L̇ [m/s]
  Vec3 w_a, w_b;   // angular velocities (half step) [rad/s]
};

struct ContactState {         // updated in place
  Vec3 pointer_a, pointer_b;  // lab-frame contact pointers n_a, n_b (MODEL §4.1)
  double phi;                 // twisting angle
  Vec3 n_prev;                // previous normal
};

struct ContactOutput {
  Vec3 force_a;         // total force on a (on b: −force_a)
  Vec3 torque_a, torque_b;
  double d = 0, x = 0;  // centre distance, x = δ/δ0
  double F_jkr = 0, F_damp = 0;  // normal force scalars (+ repulsive)
  tangential::Dissipation lost;
  bool broken = false;  // x < x_break: the contact must be deleted; no force
};

template <class NormalLaw>
[[gnu::always_inline]] inline ContactOutput evaluate_contact(const ContactModel<NormalLaw>& law, const ContactInput& in,
                                                             ContactState& st) {
  ContactOutput out;
  // MODEL §4.1: the pointers turn with their particles (no turn in a step of Δt = 0) — first,
  // so that a contact that breaks in this step books its springs' energy with this step's
  // pointers and normal.
  st.pointer_a = turn_pointer(st.pointer_a, in.w_a, law.dt);
  st.pointer_b = turn_pointer(st.pointer_b, in.w_b, law.dt);
  const double d = norm(in.r);
  out.d = d;
  out.x = law.normal.compression(d);
  if (law.normal.breaks(out.x)) {  // MODEL §2: deleted below x_break, y(x) never evaluated there
    out.broken = true;
    return out;
  }
  const Vec3 n_c = (1.0 / d) * in.r;
  out.F_jkr = law.normal.force(out.x);
  out.F_damp = damping::normal_force(law.damping, dot(in.v, n_c));  // MODEL §3
  // MODEL §4.3 twisting, with ω^{n+1/2} and the mid-step normal.
  st.phi += tangential::twist_increment(in.w_a, in.w_b, st.n_prev, n_c, law.dt);
  st.n_prev = n_c;
  if (law.inelastic && tangential::beyond_limits(law.springs, n_c, st.pointer_a, st.pointer_b, st.phi))
    out.lost = tangential::apply_inelastic_limits(law.springs, n_c, st.pointer_a, st.pointer_b, st.phi);
  const auto ft = tangential::spring_forces(law.springs, n_c, d, st.pointer_a, st.pointer_b, st.phi);
  out.force_a = (out.F_jkr + out.F_damp) * n_c + ft.force_i;
  out.torque_a = ft.torque_i;
  out.torque_b = ft.torque_j;
  return out;
}

}  // namespace dustdem
