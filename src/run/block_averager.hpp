#pragma once
// Time averages of the pressure and contact statistics over non-overlapping blocks of the
// simulated time (PHYSICS §7, §8): sampled every few steps, one row per completed block.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "run/simulation.hpp"

namespace dustdem {

struct TimeSeriesRow {
  double t_tc, phi, L_r1, P, P_jkr, P_damp, P_kin, Z, n_contacts, F_mean, F_mean_pos, n_pos, g, g_pred;
  double E_kin, E_rot, U_normal, U_roll, U_slide, U_twist, W_damp, W_roll, W_slide, W_twist, W_break;
  // kinetic_pressure.csv, not timeseries.csv: the kinetic pressure from box-frame velocities
  // and the ledger's boundary term (L̇/L) Σ m x·v at the block end.
  double P_kin_box, flow_virial;
};

// The CSV header, exactly (README documents the units).
const std::vector<std::string>& time_series_columns();
std::vector<double> values_of(const TimeSeriesRow& r);
// RUN_DIR/kinetic_pressure.csv: both kinetic pressures per block (PHYSICS §7 diagnostic).
const std::vector<std::string>& kinetic_pressure_columns();
std::vector<double> kinetic_pressure_values(const TimeSeriesRow& r);

struct BlockSums {  // partial sums of the block in progress (checkpointed)
  std::int64_t samples = 0;
  double P_jkr = 0, P_damp = 0, P_kin = 0, Z = 0, n_contacts = 0, F_mean = 0, F_mean_pos = 0, n_pos = 0;
  double t_first = 0, t_last = 0, P_kin_box = 0;
  std::vector<double> pack() const;
  static BlockSums unpack(const std::vector<double>& v);
};

class BlockAverager {
 public:
  BlockAverager(std::int64_t block_steps, std::int64_t sample_every) : block_steps_(block_steps), sample_every_(sample_every) {}
  // Called after every step; returns a row when the step closes a block.
  std::optional<TimeSeriesRow> observe(const Simulation& sim);
  const BlockSums& partial() const { return acc_; }
  void restore(const BlockSums& s) { acc_ = s; }
  std::int64_t block_steps() const { return block_steps_; }

 private:
  void sample(const Simulation& sim);
  TimeSeriesRow close(const Simulation& sim);
  std::int64_t block_steps_, sample_every_;
  BlockSums acc_;
};

}  // namespace dustdem
