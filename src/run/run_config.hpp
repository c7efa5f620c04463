#pragma once
// The fully resolved configuration of a production run; written as RUN_DIR/config.json and
// into every checkpoint, read back on resume.
#include <cstdint>
#include <string>
#include <vector>

#include "model/material.hpp"
#include "engine/simulation.hpp"

namespace dustdem {

struct RunConfig {
  std::string aggregate;   // input file
  std::string run_dir;
  MaterialInputs material;
  double dt_tc = 0.1, kn = 0.01, cv = 1e-7, phi_stop = 0.5, skin_r1 = 0.3;
  double average_window_tc = 1000;
  std::string initial_bonds = "touching";  // or "equilibrium" (SimulationConfig::bonds_at_equilibrium)
  std::int64_t sample_every = 1;
  std::vector<double> snapshot_phi = {0.01, 0.02, 0.04, 0.1, 0.2, 0.25, 0.3, 0.4, 0.5};
  double checkpoint_minutes = 30, progress_seconds = 30;
  int threads = 0;
  std::int64_t max_steps = 0;  // stop (resumably) after this many steps in all; 0: no limit
  std::int64_t n = 0;
  std::uint64_t seed = 0;
  std::string program_version;

  SimulationConfig simulation() const;
  std::int64_t block_steps() const;
  std::string to_json() const;
  // Throws std::runtime_error naming the key for a malformed configuration.
  static RunConfig from_json(const std::string& text, const std::string& where);
};

}  // namespace dustdem
