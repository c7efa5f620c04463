#pragma once
// The engine's state as plain data: everything needed to continue a run bit for bit (the
// checkpoint's content), in storage order. The engine (src/engine) fills and consumes it;
// io/ reads and writes it without knowing the engine.
#include <cstdint>
#include <vector>

#include "state/candidate_pair.hpp"
#include "state/contact_map.hpp"
#include "state/particles.hpp"
#include "state/slot_outputs.hpp"
#include "util/field_table.hpp"

namespace dustdem {

// Sums over the current contacts, from the last force evaluation.
struct StepSums {
  double virial_jkr = 0;   // Σ d F_N [J]
  double virial_damp = 0;  // Σ d F_D [J]
  double force_jkr = 0;    // Σ F_N [N]
  std::int64_t n_positive = 0;  // contacts with x > 0
  double force_positive = 0;    // Σ F_N over x > 0
};

// Running sums of the energy ledger (MODEL §10.7) [J].
struct Dissipation {
  double damp = 0, roll = 0, slide = 0, twist = 0, breaking = 0, snap_in = 0;
  double total() const { return damp + roll + slide + twist + breaking + snap_in; }
};

struct EngineState {
  double L0 = 0, t = 0, L = 0, L_build = 0, drift_bound = 0, kinetic = 0, kinetic_peculiar = 0;
  std::int64_t step = 0, rebuilds = 0;
  Particles particles;
  ContactMap contacts;
  SlotOutputs slot_outputs;  // `broken` is not part of the state (always 0 between steps)
  std::vector<CandidatePair> candidates;
  StepSums sums;
  Dissipation lost;

  // The saved candidate list no longer fits (it was built for another skin): the drift bound
  // is set past any valid skin (< 2 r1), so the engine rebuilds the list at its first step.
  // The trajectory does not depend on when the list is rebuilt.
  void ask_for_rebuild(double r1) { drift_bound = 2 * r1; }
};

inline constexpr Field<EngineState, double> kEngineScalarFields[] = {
    {"L0", "m", &EngineState::L0},
    {"t", "s", &EngineState::t},
    {"L", "m", &EngineState::L},
    {"L_build", "m", &EngineState::L_build},          // box edge at the last neighbour rebuild
    {"drift_bound", "m", &EngineState::drift_bound},  // Σ max|v| Δt since that rebuild
    {"kinetic", "J", &EngineState::kinetic},
    {"kinetic_peculiar", "J", &EngineState::kinetic_peculiar},
};
inline constexpr Field<EngineState, std::int64_t> kEngineCounterFields[] = {
    {"step", "1", &EngineState::step},
    {"rebuilds", "1", &EngineState::rebuilds},
};
inline constexpr Field<StepSums, double> kStepSumFields[] = {
    {"virial_jkr", "J", &StepSums::virial_jkr},
    {"virial_damp", "J", &StepSums::virial_damp},
    {"force_jkr", "N", &StepSums::force_jkr},
    {"force_positive", "N", &StepSums::force_positive},
};
inline constexpr Field<StepSums, std::int64_t> kStepSumCounterFields[] = {
    {"n_positive", "1", &StepSums::n_positive},
};
inline constexpr Field<Dissipation, double> kDissipationFields[] = {
    {"damp", "J", &Dissipation::damp},         {"roll", "J", &Dissipation::roll},
    {"slide", "J", &Dissipation::slide},       {"twist", "J", &Dissipation::twist},
    {"breaking", "J", &Dissipation::breaking}, {"snap_in", "J", &Dissipation::snap_in},
};

}  // namespace dustdem
