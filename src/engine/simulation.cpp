#include "engine/simulation.hpp"

#include <cmath>
#include <numbers>

#include "engine/contact_lifecycle.hpp"

namespace dustdem {

double Simulation::filling_factor() const {
  return 4.0 * std::numbers::pi * mat_.r1 * mat_.r1 * mat_.r1 * static_cast<double>(p_.size()) / (3.0 * dom_.volume());
}

// MODEL §5, one phase per line, each timed.
void Simulation::step() {
  timers_.run(Phase::Drift, [&] { drift(); });                   // steps 1-3
  timers_.run(Phase::Neighbours, [&] { update_neighbours(); });  // skin check, rebuild, re-sort
  timers_.run(Phase::Contacts, [&] { form_new_contacts(); });    // step 4: new contacts
  timers_.run(Phase::Forces, [&] { evaluate_forces(true); });    // steps 5-6, per slot
  timers_.run(Phase::Removal, [&] { remove_broken(); });         // step 4: broken contacts
  timers_.run(Phase::Gather, [&] { gather_forces(); });          // steps 5-6, per particle
  timers_.run(Phase::Kick, [&] { second_kick(); });              // step 7
  ++step_;
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k) step();
}

void Simulation::refresh_forces() {
  evaluate_forces(false);
  remove_broken();
  gather_forces();
  omega2_max_ = max_omega2(p_);
}

void Simulation::drift() {
  // MODEL §6.1: t^{n+1} = (n+1) Δt, never an accumulated sum of Δt.
  const double t_new = static_cast<double>(step_ + 1) * integrator_.dt();
  const double L_new = dom_.box().length(t_new);
  const double moved = integrator_.kick_drift_wrap(p_, dom_, L_new, dom_.box().rate(t_new),
                                                   integrator_.omega_bound(omega2_max_, torque2_max_), step_ + 1);
  candidates_.add_drift(moved);
  t_ = t_new;
  dom_.set_length(L_new);
}

void Simulation::update_neighbours() {
  const bool force_resort = cfg_.resort_every > 0 && (step_ + 1) % cfg_.resort_every == 0;
  if (force_resort || candidates_.stale(dom_.length()))
    candidates_.rebuild(p_, c_, dom_, force_resort || cfg_.resort_every < 0);
}

void Simulation::form_new_contacts() {
  first_new_slot_ = c_.size();  // new contacts are appended: slots from here were made this step
  const auto touching = candidates_.take_touching(p_, dom_, law_.normal);
  if (touching.empty()) return;
  form_contacts(touching, p_, c_, dom_, law_.normal, lost_);
}

void Simulation::evaluate_forces(bool advance_state) {
  // The initial evaluation (t = 0, or after a test sets velocities) must not advance φ.
  ContactLaw law = law_;
  if (!advance_state) law.dt = 0;
  ForcePassSums init;  // the ledger's running sums continue; the step sums start afresh
  init.roll = lost_.roll;
  init.slide = lost_.slide;
  init.twist = lost_.twist;
  init.damp = lost_.damp;
  // Damping dissipates F_D²/c over the step the state advances by (none for a refresh).
  const double Ldot = dom_.box().rate(t_);
  const ForcePassSums s = cfg_.scalar_contact_pass
                              ? evaluate_contacts_scalar(law, p_, c_, dom_, Ldot, law.dt, first_new_slot_, out_, init)
                              : evaluate_contacts(law, p_, c_, dom_, Ldot, law.dt, first_new_slot_, out_, init, packed_);
  sums_ = {s.virial_jkr, s.virial_damp, s.force_jkr, s.n_positive, s.force_positive};
  lost_.roll = s.roll;
  lost_.slide = s.slide;
  lost_.twist = s.twist;
  lost_.damp = s.damp;
  broken_ = s.broken;
}

void Simulation::remove_broken() {
  if (broken_ == 0) return;
  remove_broken_contacts(law_, p_, c_, out_, dom_, candidates_, lost_);
  broken_ = 0;
}

void Simulation::gather_forces() {
  gather_.sync(c_, p_.size());
  torque2_max_ = gather_.gather(p_, out_, dom_);
}

void Simulation::second_kick() {
  const KickSums s = integrator_.second_kick(p_, dom_);
  kinetic_ = 0.5 * mat_.m * (s.vv.x + s.vv.y + s.vv.z);  // Σ ½ m v² at n+1
  kinetic_peculiar_ = 0.5 * mat_.m * peculiar_v2(s, p_.size());
  flow_virial_ = dom_.box().rate(t_) / dom_.length() * mat_.m * (s.xv.x + s.xv.y + s.xv.z);
  omega2_max_ = s.w2max;
}

}  // namespace dustdem
