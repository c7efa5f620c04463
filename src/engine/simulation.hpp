#pragma once
// The DEM engine: the step loop of MODEL §5 in a periodic box that shrinks as MODEL §6
// says, over the units of src/engine (integrator, Verlet candidates, contact lifecycle,
// contact-force pass and gather, diagnostics) and the Domain. Knows nothing about files or
// text; observers read its state between steps.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "aggregate/aggregate.hpp"
#include "contact_kernel.hpp"
#include "engine/contact_force_pass.hpp"
#include "engine/diagnostics.hpp"
#include "engine/domain.hpp"
#include "engine/integrator.hpp"
#include "engine/verlet_candidates.hpp"
#include "jkr.hpp"
#include "model/material.hpp"
#include "engine/phase_timer.hpp"
#include "parallel/domain_decomposition.hpp"
#include "state/engine_state.hpp"

namespace dustdem {

struct SimulationConfig {
  Material material = Material::from(Material::preset("ice"));
  double dt_tc = 0.1;          // Δt / t_c
  double kn = 0.01;            // damping coefficient (MODEL §3)
  double cv = 1e-7;            // compression rate (MODEL §6.1); 0: fixed box
  double box_length = 0;       // initial edge L0 [m]; 0: MODEL §6.5 from the aggregate
  double skin_r1 = 0.6;        // Verlet skin / r1 (the trajectory does not depend on it; 0.6 was fastest: bench/RESULTS.md)
  int resort_every = -1;       // Morton re-sort: -1 at every rebuild, 0 never, k > 0 every k steps
  bool inelastic = true;       // MODEL §4.5 limits (off only in conservation tests)
  bool springs = true;         // rolling, sliding, twisting springs (off only in normal-force tests)
  // Start the bonds at the JKR equilibrium d = 2r1 − δ0 (x = 1) instead of touching (x = 0):
  // the aggregate is shrunk about its centroid by 1/c0 (see Simulation::Simulation).
  bool bonds_at_equilibrium = false;
  // Loops over fewer items run on one thread (waking threads costs more than it saves).
  std::int64_t parallel_min = 2048;
  // The contact pass through the scalar reference kernel instead of the vector one (for
  // benchmarks and comparisons; the results agree to round-off, tests/test_simd_kernel.cpp).
  bool scalar_contact_pass = false;
};

// Maximum stable Δt/t_c (MODEL §5): leapfrog needs ω_max Δt < 2 with ω_max = 1.7 (7 k_s/m)^{1/2}.
double stable_dt_limit_tc(const Material& m);

class Simulation {
 public:
  // Validates the configuration and the initial state (throws std::invalid_argument with a
  // clear message), creates the contacts from the bonds, computes the first forces.
  Simulation(const SimulationConfig& config, const std::vector<Vec3>& positions, const std::vector<Bond>& bonds);

  // Continues from a saved state (validated for consistency; throws std::invalid_argument).
  Simulation(const SimulationConfig& config, EngineState state);
  EngineState export_state() const;

  void step();
  void run(std::int64_t steps);

  // State (storage order: look particles up through id).
  const Particles& particles() const { return p_; }
  Particles& particles_mutable() { return p_; }  // tests set velocities; call refresh_forces() after
  const ContactMap& contacts() const { return c_; }
  const SimulationConfig& config() const { return cfg_; }
  double time() const { return t_; }
  std::int64_t step_count() const { return step_; }
  double box_length() const { return dom_.length(); }
  double box_rate() const { return dom_.box().rate(t_); }
  double filling_factor() const;
  const PeriodicBox& box() const { return dom_.box(); }

  // x = δ/δ0 per contact slot, from the last force evaluation.
  const DoubleArray& contact_x() const {
    require_current_records("contact_x");
    return out_.x;
  }
  // φ after the next step: the box at t^{n+1}, as step() will set it.
  double filling_factor_after_next_step() const;

  // The contact records (per slot d, x, F_jkr, F_damp: contact_x, contact_records, the
  // checkpoint's slot_outputs) are kept by every force pass, unless the caller switches to
  // keeping them on request: then only the pass of a step announced by
  // record_contacts_in_next_step() keeps them (the step is otherwise the same bit for bit,
  // and up to 9 % faster in its contact pass), and contact_x, contact_records and export_state
  // throw std::logic_error after any other step: a stale record is never handed out. The
  // production run announces each step that a snapshot, a checkpoint or the run's end follows.
  void keep_contact_records_on_request() { records_on_request_ = true; }
  void record_contacts_in_next_step() { record_next_ = true; }
  bool contact_records_current() const { return records_current_; }

  // Under a domain decomposition these (and energies, contact_records, export_state) are
  // collective: every rank must call them at the same point; they return the whole system's.
  StepSums sums() const;
  Dissipation dissipation() const;
  double kinetic_energy() const { return kinetic_; }  // translational, box frame, at integer steps
  // Translational kinetic energy relative to the mean (linear) flow in the shrinking box
  // (MODEL §7, see peculiar_v2): the part that is pressure. At integer steps.
  double peculiar_kinetic_energy() const { return kinetic_peculiar_; }
  // (L̇/L) Σ m x·v [J] at integer steps: the boundary term of the energy ledger in the shrinking
  // box, −∫P_box dV = Δ(K + U) + ΣW − Δ[(L̇/L) Σ m x·v] (see BlockAverager::close).
  double flow_virial() const { return flow_virial_; }
  Energies energies() const;
  std::vector<ContactRecord> contact_records() const;
  Vec3 linear_momentum() const { return dustdem::linear_momentum(mat_.m, p_); }
  Vec3 angular_momentum() const { return dustdem::angular_momentum(mat_.m, mat_.I, p_); }

  // Under MPI: from the whole state (the same on every rank), this rank keeps its share —
  // its particles, their ghosts, the contacts that touch its particles — and steps only that
  // from now on (parallel/domain_decomposition.hpp). The trajectory stays bitwise the one of a
  // single process. The observers' accessors (sums, dissipation, energies, contact_records,
  // export_state, total_*) are then collective and return the whole system's; refresh_forces
  // and particles() stay rank-local.
  void decompose(const Communicator& comm);
  const DomainDecomposition* decomposition() const { return dd_.get(); }
  // whole: the number of particles and of contacts over all ranks, and every particle by id.
  std::int64_t total_particles() const;
  std::int64_t total_contacts() const;
  Particles whole_particles(bool everywhere = true) const;  // false: on rank 0 only (empty elsewhere)

  PhaseTimers& timers() { return timers_; }
  std::int64_t rebuilds() const { return candidates_.rebuilds(); }
  // Recompute forces from the current state without advancing φ (after tests set velocities).
  void refresh_forces();

 private:
  void validate(const std::vector<Vec3>& positions, const std::vector<Bond>& bonds) const;
  double filling_factor_of(double L) const;
  void require_current_records(const char* what) const;
  void set_up_law();
  // The phases of step(), in MODEL §5 order.
  void drift();
  void update_neighbours();
  void form_new_contacts();
  void evaluate_forces(bool advance_state);
  void remove_broken();
  void gather_forces();    // F and T alone (refresh_forces)
  void gather_and_kick();  // F and T, then the second kick, block by block (step)
  void zero_ghost_forces();

  SimulationConfig cfg_;
  Material mat_;
  // On the heap so the law's pointer to it survives moving the Simulation.
  std::shared_ptr<const jkr::YTable> table_ = std::make_shared<const jkr::YTable>();
  ContactLaw law_;
  Integrator integrator_;
  Domain dom_;
  Particles p_;
  ContactMap c_;
  SlotOutputs out_;
  VerletCandidates candidates_;
  GatherIndex gather_;

  double t_ = 0;
  std::int64_t step_ = 0;
  std::int64_t broken_ = 0;  // contacts that broke in the last force pass
  std::size_t first_new_slot_ = 0;  // slots ≥ this were created in this step (zero twist increment)
  bool records_on_request_ = false;  // see keep_contact_records_on_request
  bool record_next_ = false;         // the next step's pass keeps the contact records
  bool records_current_ = true;      // out_'s contact records are the last pass's
  StepSums sums_;
  Dissipation lost_;
  double kinetic_ = 0, kinetic_peculiar_ = 0, flow_virial_ = 0;
  PhaseTimers timers_;
  std::shared_ptr<DomainDecomposition> dd_;  // null: one process holds everything
  std::int64_t total_particles_ = 0;
  std::int32_t owned() const;  // particles [0, owned) are this rank's (all without a decomposition)
  std::size_t own_particles() const { return std::min(p_.size(), static_cast<std::size_t>(owned())); }  // their number
  // Under MPI: the whole state on every rank (particles by id, contacts by key).
  void gather_whole(Particles& p, ContactMap& c, SlotOutputs& out) const;
};

}  // namespace dustdem
