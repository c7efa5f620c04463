#pragma once
// Contacts hot by slot, cold by key (DESIGN example 4). The force loop walks dense SoA slots;
// the open-addressing hash (key = (min id, max id)) is used only to find or insert a contact.
// Slot end `a` always holds the particle with the smaller id, so n_c points from b to a.
#include <cstdint>
#include <vector>

#include "util/field_table.hpp"
#include "util/staggered_allocator.hpp"
#include "vec3.hpp"

namespace dustdem {

inline std::uint64_t pair_key(std::int64_t id1, std::int64_t id2) {
  const auto lo = static_cast<std::uint64_t>(id1 < id2 ? id1 : id2), hi = static_cast<std::uint64_t>(id1 < id2 ? id2 : id1);
  return lo << 32 | hi;
}

class ContactMap {
 public:
  // Slot arrays (SoA). a, b: storage indices of the two particles.
  std::vector<std::int32_t> a, b;
  std::vector<std::uint64_t> key;
  DoubleArray pax, pay, paz;  // lab-frame contact pointer of a (MODEL §4.1)
  DoubleArray pbx, pby, pbz;  // lab-frame contact pointer of b
  DoubleArray phi;            // twisting angle [rad]
  DoubleArray npx, npy, npz;  // previous normal n_c (MODEL §4.3)

  std::size_t size() const { return a.size(); }
  // -1 when absent.
  std::int64_t find(std::uint64_t k) const;
  std::size_t insert(std::uint64_t k, std::int32_t ia, std::int32_t ib, Vec3 pointer_a, Vec3 pointer_b, double twist, Vec3 n_prev);
  // Removes slot s by moving the last slot into it.
  void erase(std::size_t s);
  void clear();
  // Rebuild the key index after the slot arrays were filled directly (checkpoint load).
  void rehash() { rebuild_hash(size()); }
  // After a particle permutation: new storage index of old index p is new_index[p].
  void remap_particles(const std::vector<std::int64_t>& new_index);
  // new slot k = old slot order[k]; rebuilds the hash.
  void reorder_slots(const std::vector<std::int64_t>& order);

  // The inserts and erases since the last forget_changes(), in order, for an index kept beside
  // the map (GatherIndex) to follow without a rebuild. `renumbered()`: a change the log does
  // not describe (particle remap, slot reorder, clear, rehash, or a log grown longer than a
  // rebuild) happened, and such an index must be rebuilt. Scratch: not part of the state.
  struct Change {
    bool insert;                    // else erase
    std::int64_t slot, last;        // erase: slot s, and the last slot moved into it (== s: none)
    std::int32_t a, b, a_last, b_last;
    std::uint64_t key, key_last;
  };
  const std::vector<Change>& changes() const { return changes_; }
  bool renumbered() const { return renumbered_; }
  void forget_changes() { changes_.clear(); renumbered_ = false; }

 private:
  void log(const Change& ch);
  void log_renumbered() { changes_.clear(); renumbered_ = true; }
  std::vector<Change> changes_;
  bool renumbered_ = true;
  void rebuild_hash(std::size_t capacity);
  void hash_insert(std::uint64_t k, std::int64_t slot);
  void hash_erase(std::uint64_t k);
  std::size_t bucket(std::uint64_t k) const;
  std::vector<std::uint64_t> table_key_;
  std::vector<std::int64_t> table_slot_;  // -1: empty
};

using ContactField = Field<ContactMap, DoubleArray>;

// Every floating-point field of a contact slot (the particle indices and the key are integers).
inline constexpr ContactField kContactFields[] = {
    {"pointer_ax", "1", &ContactMap::pax}, {"pointer_ay", "1", &ContactMap::pay}, {"pointer_az", "1", &ContactMap::paz},
    {"pointer_bx", "1", &ContactMap::pbx}, {"pointer_by", "1", &ContactMap::pby}, {"pointer_bz", "1", &ContactMap::pbz},
    {"phi_twist", "rad", &ContactMap::phi},
    {"n_prev_x", "1", &ContactMap::npx}, {"n_prev_y", "1", &ContactMap::npy}, {"n_prev_z", "1", &ContactMap::npz},
};

}  // namespace dustdem
