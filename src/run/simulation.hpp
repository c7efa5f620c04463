#pragma once
// The DEM engine: state, contact model and the step loop of PHYSICS §5 in a periodic box that
// shrinks as PHYSICS §6 says. Knows nothing about files or text; observers read its state.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "aggregate/aggregate.hpp"
#include "contact_kernel.hpp"
#include "jkr.hpp"
#include "model/material.hpp"
#include "run/phase_timer.hpp"
#include "space/neighbour_search.hpp"
#include "space/periodic_box.hpp"
#include "state/contact_map.hpp"
#include "state/particles.hpp"

namespace dustdem {

struct SimulationConfig {
  Material material = Material::from(Material::preset("ice"));
  double dt_tc = 0.1;          // Δt / t_c
  double kn = 0.01;            // damping coefficient (PHYSICS §3)
  double cv = 1e-7;            // compression rate (PHYSICS §6.1); 0: fixed box
  double box_length = 0;       // initial edge L0 [m]; 0: PHYSICS §6.5 from the aggregate
  double skin_r1 = 0.3;        // Verlet skin / r1
  int resort_every = -1;       // Morton re-sort: -1 at every rebuild, 0 never, k > 0 every k steps
  bool inelastic = true;       // PHYSICS §4.5 limits (off only in conservation tests)
  bool springs = true;         // rolling, sliding, twisting springs (off only in normal-force tests)
  // Start the bonds at the JKR equilibrium d = 2r1 − δ0 (x = 1) instead of touching (x = 0):
  // the aggregate is shrunk about its centroid by 1/c0 (see Simulation::Simulation).
  bool bonds_at_equilibrium = false;
  // Loops over fewer items run on one thread (waking threads costs more than it saves).
  std::int64_t parallel_min = 2048;
};

// Maximum stable Δt/t_c (PHYSICS §5): leapfrog needs ω_max Δt < 2 with ω_max = 1.7 (7 k_s/m)^{1/2}.
double stable_dt_limit_tc(const Material& m);

// Running sums of the energy ledger (PHYSICS §10.7) [J].
struct Dissipation {
  double damp = 0, roll = 0, slide = 0, twist = 0, breaking = 0, snap_in = 0;
  double total() const { return damp + roll + slide + twist + breaking + snap_in; }
};

// Sums over the current contacts and particles, from the last force evaluation.
struct StepSums {
  double virial_jkr = 0;   // Σ d F_N [J]
  double virial_damp = 0;  // Σ d F_D [J]
  double force_jkr = 0;    // Σ F_N [N]
  std::int64_t n_positive = 0;  // contacts with x > 0
  double force_positive = 0;    // Σ F_N over x > 0
};

struct Energies {
  double kinetic = 0, rotational = 0, normal = 0, roll = 0, slide = 0, twist = 0;
  double total() const { return kinetic + rotational + normal + roll + slide + twist; }
};

// Everything needed to continue a run bit for bit (the checkpoint's content), in storage order.
struct EngineState {
  static constexpr int kSlotOutputs = 13;
  static constexpr const char* kSlotOutputNames[kSlotOutputs] = {"fx", "fy", "fz", "tax", "tay", "taz", "tbx",
                                                                 "tby", "tbz", "d", "x", "F_jkr", "F_damp"};
  double L0 = 0, t = 0, L = 0, L_build = 0, drift_bound = 0, kinetic = 0, kinetic_peculiar = 0;
  std::int64_t step = 0, rebuilds = 0;
  Particles particles;
  ContactMap contacts;
  std::vector<double> slot_outputs[kSlotOutputs];
  std::vector<CandidatePair> candidates;
  StepSums sums;
  Dissipation lost;
};

// One contact as the outputs see it (PHYSICS §8): ids, state and forces of the last evaluation.
struct ContactRecord {
  std::int64_t id_a, id_b;
  double x, F_jkr, F_damp, d, phi;
  Vec3 xi, zeta;  // rolling and sliding displacements [m]
};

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
  double box_length() const { return L_; }
  double box_rate() const { return box_.rate(t_); }
  double dt() const { return dt_; }
  double filling_factor() const;
  const PeriodicBox& box() const { return box_; }

  // Per-contact results of the last force evaluation, by slot.
  const std::vector<double>& contact_distance() const { return out_d_; }
  const std::vector<double>& contact_x() const { return out_x_; }
  const std::vector<double>& contact_force_jkr() const { return out_fn_; }
  const std::vector<double>& contact_force_damp() const { return out_fd_; }

  const StepSums& sums() const { return sums_; }
  const Dissipation& dissipation() const { return lost_; }
  double kinetic_energy() const { return kinetic_; }  // translational, box frame, at integer steps
  // Translational kinetic energy relative to the mean (linear) flow in the shrinking box
  // (PHYSICS §7, see peculiar_v2): the part that is pressure. At integer steps.
  double peculiar_kinetic_energy() const { return kinetic_peculiar_; }
  // (L̇/L) Σ m x·v [J] at integer steps: the boundary term of the energy ledger in the shrinking
  // box, −∫P_box dV = Δ(K + U) + ΣW − Δ[(L̇/L) Σ m x·v] (see BlockAverager::close).
  double flow_virial() const { return flow_virial_; }
  Energies energies() const;
  std::vector<ContactRecord> contact_records() const;
  Vec3 linear_momentum() const;
  Vec3 angular_momentum() const;  // Σ (m x × v + I ω), open space only

  PhaseTimers& timers() { return timers_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  std::size_t candidate_count() const { return candidates_.size(); }
  // Recompute forces from the current state without advancing φ (after tests set velocities).
  void refresh_forces();

 private:
  void validate(const std::vector<Vec3>& positions, const std::vector<Bond>& bonds) const;
  void set_up_law();
  std::vector<std::vector<double>*> slot_outputs();
  struct KickSums {  // after the kick, per axis: Σ v_c², Σ x_c v_c, Σ x_c², Σ v_c, Σ x_c
    Vec3 vv, xv, xx, v, x;
    double w2max = 0;  // max |ω|²
  };
  KickSums kick();
  double peculiar_v2(const KickSums& s) const;
  void kick_and_drift();
  double max_omega2() const;
  void maybe_rebuild(bool force_resort);
  void rebuild(bool resort);
  void detect_new_contacts();
  void compute_forces(bool advance_state);
  void remove_broken_contacts();
  void build_gather_index();
  // Creates the contact (PHYSICS §4.1 pointers) and returns its x = δ/δ0.
  double create_contact(std::int32_t ia, std::int32_t ib);
  Quat orientation(std::int32_t k) const;
  Vec3 separation(std::int32_t a, std::int32_t b) const;  // minimum image
  struct SlotGeometry {
    Vec3 r;         // x_a − x_b, minimum image
    Vec3 n_a, n_b;  // lab-frame contact pointers
  };
  SlotGeometry slot_geometry(std::size_t slot) const;

  SimulationConfig cfg_;
  Material mat_;
  // On the heap so the law's pointer to it survives moving the Simulation.
  std::shared_ptr<const jkr::YTable> table_ = std::make_shared<const jkr::YTable>();
  ContactLaw law_;
  PeriodicBox box_;
  Particles p_;
  ContactMap c_;
  NeighbourSearch search_;
  std::vector<CandidatePair> candidates_;
  double cutoff_ = 0, skin_ = 0;
  double L_build_ = 0, drift_bound_ = 0;
  bool gather_stale_ = true;

  double t_ = 0, L_ = 0, dt_ = 0;
  std::int64_t step_ = 0, rebuilds_ = 0;

  // Per-slot outputs of the force kernel.
  std::vector<double> out_fx_, out_fy_, out_fz_, out_tax_, out_tay_, out_taz_, out_tbx_, out_tby_, out_tbz_;
  std::vector<double> out_d_, out_x_, out_fn_, out_fd_;
  std::vector<std::uint8_t> out_broken_;
  // Gather index: for particle p, entries gather_[start_[p] .. start_[p+1]) = 2 slot + side.
  std::vector<std::int64_t> gather_start_, gather_;

  StepSums sums_;
  Dissipation lost_;
  double kinetic_ = 0, kinetic_peculiar_ = 0, flow_virial_ = 0;
  std::vector<KickSums> kick_blocks_;  // per-block sums of the last kick
  double omega2_max_ = 0;   // max |ω|² at the last integer step
  double torque2_max_ = 0;  // max |T|² of the last force evaluation
  PhaseTimers timers_;
};

}  // namespace dustdem
