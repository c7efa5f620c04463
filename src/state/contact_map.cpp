#include "state/contact_map.hpp"

namespace dustdem {

std::size_t ContactMap::bucket(std::uint64_t k) const {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdull;
  k ^= k >> 33;
  return static_cast<std::size_t>(k) & (table_key_.size() - 1);
}

void ContactMap::rebuild_hash(std::size_t capacity) {
  std::size_t cap = 64;
  while (cap < 2 * capacity) cap <<= 1;
  table_key_.assign(cap, 0);
  table_slot_.assign(cap, -1);
  log_renumbered();
  for (std::size_t s = 0; s < key.size(); ++s) hash_insert(key[s], static_cast<std::int64_t>(s));
}

void ContactMap::hash_insert(std::uint64_t k, std::int64_t slot) {
  std::size_t h = bucket(k);
  while (table_slot_[h] >= 0 && table_key_[h] != k) h = (h + 1) & (table_key_.size() - 1);
  table_key_[h] = k;
  table_slot_[h] = slot;
}

// Linear probing with backward-shift deletion (no tombstones).
void ContactMap::hash_erase(std::uint64_t k) {
  const std::size_t mask = table_key_.size() - 1;
  std::size_t h = bucket(k);
  while (table_slot_[h] >= 0 && table_key_[h] != k) h = (h + 1) & mask;
  if (table_slot_[h] < 0) return;
  std::size_t hole = h;
  for (std::size_t next = (hole + 1) & mask; table_slot_[next] >= 0; next = (next + 1) & mask) {
    const std::size_t home = bucket(table_key_[next]);
    // Move `next` into the hole when its home is not cyclically in (hole, next].
    const bool in_range = hole <= next ? (home > hole && home <= next) : (home > hole || home <= next);
    if (!in_range) {
      table_key_[hole] = table_key_[next];
      table_slot_[hole] = table_slot_[next];
      hole = next;
    }
  }
  table_slot_[hole] = -1;
}

std::int64_t ContactMap::find(std::uint64_t k) const {
  if (table_key_.empty()) return -1;
  std::size_t h = bucket(k);
  while (table_slot_[h] >= 0) {
    if (table_key_[h] == k) return table_slot_[h];
    h = (h + 1) & (table_key_.size() - 1);
  }
  return -1;
}

std::size_t ContactMap::insert(std::uint64_t k, std::int32_t ia, std::int32_t ib, Vec3 pointer_a, Vec3 pointer_b, double twist, Vec3 n_prev) {
  if (2 * (size() + 1) > table_key_.size()) rebuild_hash(2 * (size() + 1));
  const std::size_t s = size();
  a.push_back(ia); b.push_back(ib); key.push_back(k);
  pax.push_back(pointer_a.x); pay.push_back(pointer_a.y); paz.push_back(pointer_a.z);
  pbx.push_back(pointer_b.x); pby.push_back(pointer_b.y); pbz.push_back(pointer_b.z);
  phi.push_back(twist);
  npx.push_back(n_prev.x); npy.push_back(n_prev.y); npz.push_back(n_prev.z);
  hash_insert(k, static_cast<std::int64_t>(s));
  log({true, static_cast<std::int64_t>(s), static_cast<std::int64_t>(s), ia, ib, ia, ib, k, k});
  return s;
}

void ContactMap::log(const Change& ch) {
  if (renumbered_) return;  // the follower rebuilds anyway
  if (changes_.size() > size() + 1024) return log_renumbered();  // replaying would cost more than a rebuild
  changes_.push_back(ch);
}

void ContactMap::erase(std::size_t s) {
  hash_erase(key[s]);
  const std::size_t last = size() - 1;
  log({false, static_cast<std::int64_t>(s), static_cast<std::int64_t>(last), a[s], b[s], a[last], b[last], key[s], key[last]});
  if (s != last) {
    a[s] = a[last]; b[s] = b[last]; key[s] = key[last];
    for (const auto& f : kContactFields) (this->*f.member)[s] = (this->*f.member)[last];
    hash_insert(key[s], static_cast<std::int64_t>(s));
  }
  for (const auto& f : kContactFields) (this->*f.member).pop_back();
  a.pop_back(); b.pop_back(); key.pop_back();
}

void ContactMap::clear() {
  for (const auto& f : kContactFields) (this->*f.member).clear();
  a.clear(); b.clear(); key.clear();
  table_key_.clear();
  table_slot_.clear();
  log_renumbered();
}

void ContactMap::remap_particles(const std::vector<std::int64_t>& new_index) {
  for (std::size_t s = 0; s < size(); ++s) {
    a[s] = static_cast<std::int32_t>(new_index[a[s]]);
    b[s] = static_cast<std::int32_t>(new_index[b[s]]);
  }
  log_renumbered();
}

void ContactMap::reorder_slots(const std::vector<std::int64_t>& order) {
  auto apply = [&](auto& v) {
    auto old = v;
    for (std::size_t k = 0; k < order.size(); ++k) v[k] = old[order[k]];
  };
  apply(a); apply(b); apply(key);
  for (const auto& f : kContactFields) apply(this->*f.member);
  rebuild_hash(size());
}

}  // namespace dustdem
