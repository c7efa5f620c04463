#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "engine/contact_lifecycle.hpp"

namespace dustdem {

double Simulation::filling_factor_of(double L) const {
  return 4.0 * std::numbers::pi * mat_.r1 * mat_.r1 * mat_.r1 * static_cast<double>(total_particles()) / (3.0 * (L * L * L));
}

double Simulation::filling_factor() const { return filling_factor_of(dom_.length()); }

double Simulation::filling_factor_after_next_step() const {
  return filling_factor_of(dom_.box().length(static_cast<double>(step_ + 1) * integrator_.dt()));  // as drift() sets L
}

void Simulation::require_current_records(const char* what) const {
  if (!records_current_)
    throw std::logic_error(fmt::format("{} at step {}: the contact records of this step were not kept "
                                       "(call record_contacts_in_next_step() before the step)", what, step_));
}

std::int64_t Simulation::total_particles() const { return dd_ ? total_particles_ : static_cast<std::int64_t>(p_.size()); }

std::int64_t Simulation::total_contacts() const {
  if (!dd_) return static_cast<std::int64_t>(c_.size());
  std::int64_t mine = 0;  // each contact counted by the rank that owns its end a
  for (std::size_t s = 0; s < c_.size(); ++s) mine += static_cast<std::size_t>(c_.a[s]) < dd_->n_owned() ? 1 : 0;
  return dd_->comm().sum(mine);
}

Particles Simulation::whole_particles(bool everywhere) const { return dd_ ? dd_->gather_owned(p_, everywhere) : p_; }

void Simulation::decompose(const Communicator& comm) {
  total_particles_ = static_cast<std::int64_t>(p_.size());
  if (cfg_.scalar_contact_pass)
    throw std::invalid_argument("domain decomposition: the scalar reference contact pass runs on one process only");
  if (mat_.delta_c >= candidates_.cutoff() - 2 * mat_.r1)
    throw std::invalid_argument("domain decomposition: the Verlet skin must exceed the longest contact's stretch delta_c");
  dd_ = std::make_shared<DomainDecomposition>(comm, candidates_.cutoff());
  // The ledger's running sums are the whole system's on every rank: rank 0 keeps them, the
  // others count from zero (dissipation() adds the ranks' shares).
  // The same holds for the last pass's sums until the next pass recomputes them.
  if (comm.rank() != 0) {
    lost_ = Dissipation{};
    sums_ = StepSums{};
  }
  dd_->scatter_whole(p_, c_, out_, dom_.length());
  candidates_.rebuild(p_, c_, dom_, false);
}

std::int32_t Simulation::owned() const {
  return dd_ ? static_cast<std::int32_t>(dd_->n_owned()) : std::numeric_limits<std::int32_t>::max();
}

void Simulation::gather_whole(Particles& p, ContactMap& c, SlotOutputs& out) const { dd_->gather_whole(p_, c_, out_, p, c, out); }

StepSums Simulation::sums() const {
  if (!dd_) return sums_;
  const auto g = dd_->comm().sum_in_rank_order({sums_.virial_jkr, sums_.virial_damp, sums_.force_jkr, sums_.force_positive,
                                                static_cast<double>(sums_.n_positive)});
  StepSums s;
  s.virial_jkr = g[0]; s.virial_damp = g[1]; s.force_jkr = g[2]; s.force_positive = g[3];
  s.n_positive = static_cast<std::int64_t>(g[4]);
  return s;
}

Dissipation Simulation::dissipation() const {
  if (!dd_) return lost_;
  const auto g = dd_->comm().sum_in_rank_order({lost_.damp, lost_.roll, lost_.slide, lost_.twist, lost_.breaking, lost_.snap_in});
  Dissipation d;
  d.damp = g[0]; d.roll = g[1]; d.slide = g[2]; d.twist = g[3]; d.breaking = g[4]; d.snap_in = g[5];
  return d;
}

Energies Simulation::energies() const {
  if (!dd_) return stored_energies(law_, mat_.m, mat_.I, p_, c_, dom_);
  // Each rank its own particles and the contacts it books, then the ranks in rank order.
  const Energies e = stored_energies(law_, mat_.m, mat_.I, p_, c_, dom_, owned());
  const auto g = dd_->comm().sum_in_rank_order({e.kinetic, e.rotational, e.normal, e.roll, e.slide, e.twist});
  Energies sum;
  sum.kinetic = g[0]; sum.rotational = g[1]; sum.normal = g[2]; sum.roll = g[3]; sum.slide = g[4]; sum.twist = g[5];
  return sum;
}

std::vector<ContactRecord> Simulation::contact_records() const {
  require_current_records("contact_records");
  if (!dd_) return dustdem::contact_records(law_, p_, c_, out_, dom_);
  Particles p;
  ContactMap c;
  SlotOutputs out;
  gather_whole(p, c, out);
  return dustdem::contact_records(law_, p, c, out, dom_);
}

// MODEL §5, one phase per line, each timed.
void Simulation::step() {
  timers_.run(Phase::Drift, [&] { drift(); });                   // steps 1-3
  timers_.run(Phase::Neighbours, [&] { update_neighbours(); });  // skin check, rebuild, re-sort
  timers_.run(Phase::Contacts, [&] { form_new_contacts(); });    // step 4: new contacts
  timers_.run(Phase::Forces, [&] { evaluate_forces(true); });    // steps 5-6, per slot
  timers_.run(Phase::Removal, [&] { remove_broken(); });         // step 4: broken contacts
  timers_.run(Phase::GatherKick, [&] { gather_and_kick(); });    // steps 5-6 per particle, step 7
  ++step_;
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k) step();
}

void Simulation::refresh_forces() {
  evaluate_forces(false);
  remove_broken();
  gather_forces();
}

void Simulation::drift() {
  // MODEL §6.1: t^{n+1} = (n+1) Δt, never an accumulated sum of Δt.
  const double t_new = static_cast<double>(step_ + 1) * integrator_.dt();
  const double L_new = dom_.box().length(t_new);
  const double moved = integrator_.kick_drift_wrap(p_, dom_, L_new, dom_.box().rate(t_new), step_ + 1);
  candidates_.add_drift(moved);
  t_ = t_new;
  dom_.set_length(L_new);
  if (dd_) dd_->update_ghosts(p_);
}

void Simulation::update_neighbours() {
  if (dd_) {  // all ranks rebuild together; the storage order is the decomposition's
    if (dd_->comm().any(candidates_.stale(dom_.length()))) {
      dd_->redistribute(p_, c_, out_, dom_.length());
      candidates_.rebuild(p_, c_, dom_, false);
    }
    return;
  }
  const bool force_resort = cfg_.resort_every > 0 && (step_ + 1) % cfg_.resort_every == 0;
  if (force_resort || candidates_.stale(dom_.length()))
    candidates_.rebuild(p_, c_, dom_, force_resort || cfg_.resort_every < 0);
}

void Simulation::form_new_contacts() {
  first_new_slot_ = c_.size();  // new contacts are appended: slots from here were made this step
  auto touching = candidates_.take_touching(p_, dom_, law_.normal);
  if (dd_) {  // a pair of two ghosts is the business of their owners
    const auto n_owned = static_cast<std::int32_t>(dd_->n_owned());
    std::erase_if(touching, [n_owned](const CandidatePair& pr) { return pr.a >= n_owned && pr.b >= n_owned; });
  }
  if (touching.empty()) return;
  form_contacts(touching, p_, c_, dom_, law_.normal, lost_, owned());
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
  // A refresh keeps them always; a step only when asked to, in the on-request mode.
  const bool keep_records = !records_on_request_ || record_next_ || !advance_state || cfg_.scalar_contact_pass;
  if (advance_state) record_next_ = false;
  const ForcePassSums s = cfg_.scalar_contact_pass
                              ? evaluate_contacts_scalar(law, p_, c_, dom_, Ldot, law.dt, first_new_slot_, out_, init)
                              : evaluate_contacts(law, p_, c_, dom_, Ldot, law.dt, first_new_slot_, out_, init, owned(), keep_records);
  records_current_ = keep_records;
  sums_ = {s.virial_jkr, s.virial_damp, s.force_jkr, s.n_positive, s.force_positive};
  lost_.roll = s.roll;
  lost_.slide = s.slide;
  lost_.twist = s.twist;
  lost_.damp = s.damp;
  broken_ = s.broken;
}

void Simulation::remove_broken() {
  if (broken_ == 0) return;
  remove_broken_contacts(law_, p_, c_, out_, dom_, candidates_, lost_, owned());
  broken_ = 0;
}

void Simulation::gather_forces() {
  gather_.sync(c_, p_.size());
  gather_.gather(p_, out_, dom_);
  zero_ghost_forces();
}

void Simulation::zero_ghost_forces() {
  // A ghost's force is its owner's business: here it only drifts with the values sent.
  for (std::size_t k = own_particles(); k < p_.size(); ++k) p_.fx[k] = p_.fy[k] = p_.fz[k] = p_.tx[k] = p_.ty[k] = p_.tz[k] = 0;
}

void Simulation::gather_and_kick() {
  gather_.sync(c_, p_.size());
  zero_ghost_forces();  // the gather and the kick below cover the own particles only
  KickSums s = integrator_.second_kick(p_, dom_, own_particles(),
                                       [this](std::int64_t begin, std::int64_t end) { gather_.gather_range(p_, out_, begin, end); });
  if (dd_) {
    // The whole system's sums, rank by rank, in rank order.
    const auto all = dd_->comm().all_gather(std::vector<double>{s.vv.x, s.vv.y, s.vv.z, s.xv.x, s.xv.y, s.xv.z, s.xx.x, s.xx.y, s.xx.z,
                                                                s.v.x, s.v.y, s.v.z, s.x.x, s.x.y, s.x.z});
    KickSums g;
    for (std::size_t r = 0; r < all.size(); r += 15)
      g += KickSums{{all[r], all[r + 1], all[r + 2]}, {all[r + 3], all[r + 4], all[r + 5]}, {all[r + 6], all[r + 7], all[r + 8]},
                    {all[r + 9], all[r + 10], all[r + 11]}, {all[r + 12], all[r + 13], all[r + 14]}};
    s = g;
  }
  const auto n = static_cast<std::size_t>(total_particles());
  kinetic_ = 0.5 * mat_.m * (s.vv.x + s.vv.y + s.vv.z);  // Σ ½ m v² at n+1
  kinetic_peculiar_ = 0.5 * mat_.m * peculiar_v2(s, n);
  flow_virial_ = dom_.box().rate(t_) / dom_.length() * mat_.m * (s.xv.x + s.xv.y + s.xv.z);
}

}  // namespace dustdem
