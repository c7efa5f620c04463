#pragma once
// Per-slot results of the contact-force pass (SoA, one entry per contact slot): what the
// kernel returns for each contact, kept until the gather adds it to the particles and the
// outputs (snapshots, checkpoint) read it. Slot k belongs to contact slot k of the ContactMap.
#include <cstdint>
#include <vector>

#include "util/field_table.hpp"
#include "util/staggered_allocator.hpp"
#include "vec3.hpp"

namespace dustdem {

// Two forms of the same results. The fields of the table below are the contact records the
// observers read (snapshots, checkpoints, contact_records); the vector pass writes them only in
// the steps that keep records. `ends` is what the gather reads, written by every pass: per end
// one 64-byte record, so the gather loads one line per entry where it gathered from six arrays
// (bench/RESULTS.md, session 23). It is not state: each pass rewrites it before a gather reads it.
struct SlotOutputs {
  DoubleArray fx, fy, fz;     // total force on end a [N] (on b: the opposite)
  DoubleArray tax, tay, taz;  // torque on end a [N m]
  DoubleArray tbx, tby, tbz;  // torque on end b [N m]
  DoubleArray d;              // centre distance [m]
  DoubleArray x;              // x = δ/δ0
  DoubleArray F_jkr, F_damp;  // normal force scalars [N], + repulsive
  std::vector<std::uint8_t> broken;   // 1: the contact broke in this pass (not kept across steps)
  // What each end gets, by entry e = 2 slot + side (0: a, 1: b): ends[8e .. 8e + 8) =
  // [F_x, F_y, F_z, T_x, T_y, T_z, 0, 0], with +F and T_a for end a, −F and T_b for end b.
  static constexpr std::size_t kEndWidth = 8;
  DoubleArray ends;

  // Slot k's two end records. (kernels/simd_lanes.hpp's store_end_records writes the same
  // layout for W slots at once.)
  void store_ends(std::size_t k, Vec3 f, Vec3 ta, Vec3 tb) {
    double* e = ends.data() + 2 * kEndWidth * k;
    const double both[2 * kEndWidth] = {f.x, f.y, f.z, ta.x, ta.y, ta.z, 0, 0, -f.x, -f.y, -f.z, tb.x, tb.y, tb.z, 0, 0};
    for (std::size_t j = 0; j < 2 * kEndWidth; ++j) e[j] = both[j];
  }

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
  ends.resize(2 * kEndWidth * n);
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
  for (std::size_t j = 0; j < 2 * kEndWidth; ++j) ends[2 * kEndWidth * k + j] = ends[2 * kEndWidth * last + j];
  ends.resize(2 * kEndWidth * last);
}

}  // namespace dustdem
