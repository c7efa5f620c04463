#pragma once
// Time averages of the pressure and contact statistics over non-overlapping blocks of the
// simulated time (MODEL §7, §8): sampled every few steps, one row per completed block.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "state/block_sums.hpp"
#include "util/field_table.hpp"

namespace dustdem {

struct TimeSeriesRow {
  double t_tc, phi, L_r1, P, P_jkr, P_damp, P_kin, Z, n_contacts, F_mean, F_mean_pos, n_pos, g, g_pred;
  double E_kin, E_rot, U_normal, U_roll, U_slide, U_twist, W_damp, W_roll, W_slide, W_twist, W_break;
  // kinetic_pressure.csv, not timeseries.csv: the kinetic pressure from box-frame velocities
  // and the ledger's boundary term (L̇/L) Σ m x·v at the block end.
  double P_kin_box, flow_virial;
};

using TimeSeriesColumn = Field<TimeSeriesRow, double>;

// RUN_DIR/timeseries.csv, column by column: the header is the names, a row the members.
inline constexpr TimeSeriesColumn kTimeSeriesColumns[] = {
    {"t_tc", "t_c", &TimeSeriesRow::t_tc},        {"phi", "1", &TimeSeriesRow::phi},
    {"L_r1", "r1", &TimeSeriesRow::L_r1},         {"P", "Pa", &TimeSeriesRow::P},
    {"P_jkr", "Pa", &TimeSeriesRow::P_jkr},       {"P_damp", "Pa", &TimeSeriesRow::P_damp},
    {"P_kin", "Pa", &TimeSeriesRow::P_kin},       {"Z", "1", &TimeSeriesRow::Z},
    {"n_contacts", "1", &TimeSeriesRow::n_contacts}, {"F_mean", "N", &TimeSeriesRow::F_mean},
    {"F_mean_pos", "N", &TimeSeriesRow::F_mean_pos}, {"n_pos", "1", &TimeSeriesRow::n_pos},
    {"g", "1", &TimeSeriesRow::g},                {"g_pred", "1", &TimeSeriesRow::g_pred},
    {"E_kin", "J", &TimeSeriesRow::E_kin},        {"E_rot", "J", &TimeSeriesRow::E_rot},
    {"U_normal", "J", &TimeSeriesRow::U_normal},  {"U_roll", "J", &TimeSeriesRow::U_roll},
    {"U_slide", "J", &TimeSeriesRow::U_slide},    {"U_twist", "J", &TimeSeriesRow::U_twist},
    {"W_damp", "J", &TimeSeriesRow::W_damp},      {"W_roll", "J", &TimeSeriesRow::W_roll},
    {"W_slide", "J", &TimeSeriesRow::W_slide},    {"W_twist", "J", &TimeSeriesRow::W_twist},
    {"W_break", "J", &TimeSeriesRow::W_break},
};
// RUN_DIR/kinetic_pressure.csv: both kinetic pressures per block (MODEL §7 diagnostic).
inline constexpr TimeSeriesColumn kKineticPressureColumns[] = {
    {"t_tc", "t_c", &TimeSeriesRow::t_tc},           {"phi", "1", &TimeSeriesRow::phi},
    {"P_kin", "Pa", &TimeSeriesRow::P_kin},          {"P_kin_box", "Pa", &TimeSeriesRow::P_kin_box},
    {"flow_virial", "J", &TimeSeriesRow::flow_virial},
};

// The header of a table, and a row's values in the same order.
template <std::size_t N>
std::vector<std::string> column_names(const TimeSeriesColumn (&table)[N]) {
  std::vector<std::string> out;
  for (const auto& c : table) out.emplace_back(c.name);
  return out;
}
template <std::size_t N>
std::vector<double> column_values(const TimeSeriesColumn (&table)[N], const TimeSeriesRow& r) {
  std::vector<double> out;
  for (const auto& c : table) out.push_back(r.*c.member);
  return out;
}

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
