#pragma once
// Per-slot results of the contact-force pass (SoA, one entry per contact slot): what the
// kernel returns for each contact, kept until the gather adds it to the particles and the
// outputs (snapshots, checkpoint) read it. Slot k belongs to contact slot k of the ContactMap.
#include <cstdint>
#include <vector>

#include "util/field_table.hpp"
#include "util/staggered_allocator.hpp"

namespace dustdem {

struct SlotOutputs {
  DoubleArray fx, fy, fz;     // total force on end a [N] (on b: the opposite)
  DoubleArray tax, tay, taz;  // torque on end a [N m]
  DoubleArray tbx, tby, tbz;  // torque on end b [N m]
  DoubleArray d;              // centre distance [m]
  DoubleArray x;              // x = δ/δ0
  DoubleArray F_jkr, F_damp;  // normal force scalars [N], + repulsive
  std::vector<std::uint8_t> broken;   // 1: the contact broke in this pass (not kept across steps)

  std::size_t size() const { return d.size(); }
  void resize(std::size_t n);
  // Removes slot k by moving the last slot into it (as ContactMap::erase does).
  void erase(std::size_t k);
};

using SlotOutputField = Field<SlotOutputs, DoubleArray>;

inline constexpr SlotOutputField kSlotOutputFields[] = {
    {"fx", "N", &SlotOutputs::fx},       {"fy", "N", &SlotOutputs::fy},       {"fz", "N", &SlotOutputs::fz},
    {"tax", "N m", &SlotOutputs::tax},   {"tay", "N m", &SlotOutputs::tay},   {"taz", "N m", &SlotOutputs::taz},
    {"tbx", "N m", &SlotOutputs::tbx},   {"tby", "N m", &SlotOutputs::tby},   {"tbz", "N m", &SlotOutputs::tbz},
    {"d", "m", &SlotOutputs::d},         {"x", "1", &SlotOutputs::x},         {"F_jkr", "N", &SlotOutputs::F_jkr},
    {"F_damp", "N", &SlotOutputs::F_damp},
};

inline void SlotOutputs::resize(std::size_t n) {
  for (const auto& f : kSlotOutputFields) (this->*f.member).resize(n);
  broken.assign(n, 0);
}

inline void SlotOutputs::erase(std::size_t k) {
  const std::size_t last = size() - 1;
  for (const auto& f : kSlotOutputFields) {
    auto& v = this->*f.member;
    v[k] = v[last];
    v.pop_back();
  }
  broken[k] = broken[last];
  broken.pop_back();
}

}  // namespace dustdem
