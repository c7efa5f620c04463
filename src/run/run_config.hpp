#pragma once
// The fully resolved configuration of a production run; written as RUN_DIR/config.json and
// into every checkpoint, read back on resume.
#include <cstdint>
#include <string>
#include <vector>

#include "model/material.hpp"
#include "engine/simulation.hpp"

namespace dustdem {

// The φ milestones of the paper's figures: --snapshot-phi when not given.
inline std::vector<double> default_snapshot_phi() { return {0.01, 0.02, 0.04, 0.1, 0.2, 0.25, 0.3, 0.4, 0.5}; }

struct RunConfig {
  std::string aggregate;   // input file
  std::string run_dir;
  MaterialInputs material;
  double dt_tc = 0.1, kn = 0.01, cv = 1e-7, phi_stop = 0.5, skin_r1 = 0.6;
  double average_window_tc = 1000;
  std::string initial_bonds = "touching";  // or "equilibrium" (SimulationConfig::bonds_at_equilibrium)
  std::int64_t sample_every = 1;
  std::vector<double> snapshot_phi = default_snapshot_phi();
  double checkpoint_minutes = 30, progress_seconds = 30;
  int threads = 0;
  std::int64_t max_steps = 0;  // stop (resumably) after this many steps in all; 0: no limit
  std::int64_t n = 0;
  std::uint64_t seed = 0;
  std::string program_version;

  SimulationConfig simulation() const;
  std::int64_t block_steps() const;
  // Every option checked for finiteness and physical range, in one place, before anything is
  // written: compress calls it on the options, resume on the checkpoint's configuration with
  // the overrides applied. Throws std::invalid_argument naming the option and the value.
  // snapshot_phi must be increasing (parse_phi_list sorts what the user gives).
  void validate() const;
  // At the start of a run, once the starting filling factor phi0 is known: φ_stop above it;
  // a snapshot list the user gave must lie in (phi0, φ_stop]. The default list is fitted
  // instead: milestones at or below phi0 (a small aggregate starts above 0.01) are dropped,
  // those above φ_stop kept for a resume with a higher --phi-stop. (Not on resume: a lower
  // --phi-stop there just leaves the snapshots above it unwritten.)
  void apply_start(double phi0);
  std::string to_json() const;
  // Throws std::runtime_error naming the key for a malformed configuration.
  static RunConfig from_json(const std::string& text, const std::string& where);
};

// Densest packing of equal spheres (Kepler, π/√18 ≈ 0.7405): no filling factor reaches it, so
// φ_stop and the snapshot φ lie below it (random close packing is about 0.64).
inline constexpr double kPhiMax = 0.74;

// --snapshot-phi: comma-separated filling factors, sorted, exact repeats dropped; "" is no
// snapshots. Throws std::invalid_argument naming the entry that is not a number.
std::vector<double> parse_phi_list(const std::string& text);

}  // namespace dustdem
