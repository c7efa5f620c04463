#pragma once
// Partial sums of the averaging block in progress (MODEL §7, §8): checkpointed so that a
// resumed run closes the block exactly as an uninterrupted one.
#include <cstdint>

#include "util/field_table.hpp"

namespace dustdem {

struct BlockSums {
  std::int64_t samples = 0;
  double P_jkr = 0, P_damp = 0, P_kin = 0, Z = 0, n_contacts = 0, F_mean = 0, F_mean_pos = 0, n_pos = 0;
  double t_first = 0, t_last = 0, P_kin_box = 0;
};

inline constexpr Field<BlockSums, std::int64_t> kBlockSumCounterFields[] = {
    {"samples", "1", &BlockSums::samples},
};
inline constexpr Field<BlockSums, double> kBlockSumFields[] = {
    {"P_jkr", "Pa", &BlockSums::P_jkr},           {"P_damp", "Pa", &BlockSums::P_damp},
    {"P_kin", "Pa", &BlockSums::P_kin},           {"Z", "1", &BlockSums::Z},
    {"n_contacts", "1", &BlockSums::n_contacts},  {"F_mean", "N", &BlockSums::F_mean},
    {"F_mean_pos", "N", &BlockSums::F_mean_pos},  {"n_pos", "1", &BlockSums::n_pos},
    {"t_first", "s", &BlockSums::t_first},        {"t_last", "s", &BlockSums::t_last},
    {"P_kin_box", "Pa", &BlockSums::P_kin_box},
};

}  // namespace dustdem
