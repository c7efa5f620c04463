#include "parallel/domain_decomposition.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

namespace dustdem {

namespace {

// The fields a ghost needs: position, velocity, angular velocity (the first 9 rows of
// kParticleFields); an owned particle travels with all of them (force and torque too).
constexpr std::size_t kKinematicFields = 9;
constexpr std::size_t kAllFields = std::size(kParticleFields);
static_assert(kAllFields == 15, "x, v, w, F, T");

class Bytes {
 public:
  explicit Bytes(std::vector<char>& b) : b_(b) {}
  template <class T>
  void put(const T& v) {
    const auto* c = reinterpret_cast<const char*>(&v);
    b_.insert(b_.end(), c, c + sizeof(T));
  }

 private:
  std::vector<char>& b_;
};

class Reader {
 public:
  explicit Reader(const std::vector<char>& b) : b_(b) {}
  template <class T>
  T get() {
    if (at_ + sizeof(T) > b_.size()) throw std::runtime_error("domain decomposition: truncated message");
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  bool done() const { return at_ == b_.size(); }

 private:
  const std::vector<char>& b_;
  std::size_t at_ = 0;
};

struct ParticleRecord {
  std::int64_t id;
  double f[kAllFields];
};
struct ContactRecord {
  std::uint64_t key;
  std::int64_t id_a, id_b;
  double f[std::size(kContactFields)];
  double o[std::size(kSlotOutputFields)];  // the last force pass's results (checkpointed)
};

// Every record in the buffers received from the ranks, in rank order.
template <class Record, class ReadOne>
std::vector<Record> read_records(const std::vector<std::vector<char>>& buffers, ReadOne read_one) {
  std::vector<Record> out;
  for (const auto& buf : buffers) {
    Reader r(buf);
    while (!r.done()) out.push_back(read_one(r));
  }
  return out;
}

double scaled(double x, double L) {
  const double s = x / L + 0.5;
  return s < 0 ? 0.0 : (s >= 1.0 ? std::nextafter(1.0, 0.0) : s);
}

}  // namespace

void DomainDecomposition::scatter_whole(Particles& p, ContactMap& c, SlotOutputs& out, double L) {
  std::vector<char> mine(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) mine[k] = p.id[k] % comm_.size() == comm_.rank();
  redistribute_marked(p, c, out, L, mine);
}

void DomainDecomposition::redistribute(Particles& p, ContactMap& c, SlotOutputs& out, double L) {
  std::vector<char> mine(p.size(), 0);
  std::fill(mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(n_owned_), 1);
  redistribute_marked(p, c, out, L, mine);
}

void DomainDecomposition::redistribute_marked(Particles& p, ContactMap& c, SlotOutputs& out, double L, const std::vector<char>& mine) {
  const int R = comm_.size(), me = comm_.rank();
  // 1. New cuts from every rank's own particles (the same on every rank).
  std::vector<double> sx, sy, sz;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (mine[k]) { sx.push_back(scaled(p.x[k], L)); sy.push_back(scaled(p.y[k], L)); sz.push_back(scaled(p.z[k], L)); }
  decomposition_ = Decomposition::balanced(processor_grid(R), sx, sy, sz,
                                           [this](const std::vector<std::int64_t>& counts) { return comm_.sum(counts); });
  std::vector<int> owner(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) owner[k] = decomposition_.owner(scaled(p.x[k], L), scaled(p.y[k], L), scaled(p.z[k], L));
  std::int64_t leaving = 0;
  if (redistributions_ > 0)
    for (std::size_t k = 0; k < p.size(); ++k) leaving += mine[k] && owner[k] != me ? 1 : 0;
  migrations_ += comm_.sum(leaving);

  // 2. Own particles to their new owners, each contact with an own end to the owners of both ends.
  std::vector<std::vector<char>> particles_out(static_cast<std::size_t>(R)), contacts_out(static_cast<std::size_t>(R));
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!mine[k]) continue;
    Bytes b(particles_out[static_cast<std::size_t>(owner[k])]);
    b.put(p.id[k]);
    for (const auto& f : kParticleFields) b.put((p.*f.member)[k]);
  }
  for (std::size_t s = 0; s < c.size(); ++s) {
    const auto a = static_cast<std::size_t>(c.a[s]), bb = static_cast<std::size_t>(c.b[s]);
    if (!mine[a] && !mine[bb]) continue;
    for (int dest : {owner[a], owner[bb]}) {
      Bytes b(contacts_out[static_cast<std::size_t>(dest)]);
      b.put(c.key[s]);
      b.put(p.id[a]);
      b.put(p.id[bb]);
      for (const auto& f : kContactFields) b.put((c.*f.member)[s]);
      for (const auto& f : kSlotOutputFields) b.put(s < out.size() ? (out.*f.member)[s] : 0.0);
      if (owner[a] == owner[bb]) break;  // one copy to a rank that owns both ends
    }
  }
  const auto particles_in = comm_.all_to_all(particles_out);
  const auto contacts_in = comm_.all_to_all(contacts_out);

  std::vector<ParticleRecord> own = read_records<ParticleRecord>(particles_in, [](Reader& r) {
    ParticleRecord rec{};
    rec.id = r.get<std::int64_t>();
    for (double& v : rec.f) v = r.get<double>();
    return rec;
  });
  std::sort(own.begin(), own.end(), [](const ParticleRecord& u, const ParticleRecord& v) { return u.id < v.id; });
  std::vector<ContactRecord> contacts = read_records<ContactRecord>(contacts_in, [](Reader& r) {
    ContactRecord rec{};
    rec.key = r.get<std::uint64_t>();
    rec.id_a = r.get<std::int64_t>();
    rec.id_b = r.get<std::int64_t>();
    for (double& v : rec.f) v = r.get<double>();
    for (double& v : rec.o) v = r.get<double>();
    return rec;
  });
  // Both holders of a contact send it: the copies are identical (evaluated from the same
  // inputs); one is kept.
  std::sort(contacts.begin(), contacts.end(), [](const ContactRecord& u, const ContactRecord& v) { return u.key < v.key; });
  contacts.erase(std::unique(contacts.begin(), contacts.end(), [](const ContactRecord& u, const ContactRecord& v) { return u.key == v.key; }),
                 contacts.end());

  // 3. Ghosts: each own particle to every other rank whose brick lies within the halo.
  std::vector<std::vector<char>> ghosts_out(static_cast<std::size_t>(R));
  std::vector<std::vector<std::int64_t>> send(static_cast<std::size_t>(R));
  const double halo2 = halo_ * halo_;
  for (std::size_t k = 0; k < own.size(); ++k) {
    const double s0 = scaled(own[k].f[0], L), s1 = scaled(own[k].f[1], L), s2 = scaled(own[k].f[2], L);
    for (int r = 0; r < R; ++r) {
      if (r == me || decomposition_.distance2(r, s0, s1, s2, L) >= halo2) continue;
      send[static_cast<std::size_t>(r)].push_back(static_cast<std::int64_t>(k));
      Bytes b(ghosts_out[static_cast<std::size_t>(r)]);
      b.put(own[k].id);
      for (std::size_t f = 0; f < kKinematicFields; ++f) b.put(own[k].f[f]);
    }
  }
  const auto ghosts_in = comm_.all_to_all(ghosts_out);

  // 4. The local arrays: own particles in id order, then the ghosts rank by rank.
  std::size_t n_ghosts = 0;
  for (const auto& buf : ghosts_in) n_ghosts += buf.size() / (sizeof(std::int64_t) + kKinematicFields * sizeof(double));
  Particles q;
  q.resize(own.size() + n_ghosts);
  for (std::size_t k = 0; k < own.size(); ++k) {
    q.id[k] = own[k].id;
    std::size_t f = 0;
    for (const auto& field : kParticleFields) (q.*field.member)[k] = own[k].f[f++];
  }
  partners_.clear();
  send_.clear();
  recv_begin_.clear();
  recv_count_.clear();
  std::size_t at = own.size();
  for (int r = 0; r < R; ++r) {
    Reader rd(ghosts_in[static_cast<std::size_t>(r)]);
    const std::size_t begin = at;
    while (!rd.done()) {
      q.id[at] = rd.get<std::int64_t>();
      for (std::size_t f = 0; f < kKinematicFields; ++f) (q.*kParticleFields[f].member)[at] = rd.get<double>();
      for (std::size_t f = kKinematicFields; f < kAllFields; ++f) (q.*kParticleFields[f].member)[at] = 0.0;
      ++at;
    }
    if (at > begin || !send[static_cast<std::size_t>(r)].empty()) {
      partners_.push_back(r);
      send_.push_back(send[static_cast<std::size_t>(r)]);
      recv_begin_.push_back(begin);
      recv_count_.push_back(at - begin);
    }
  }
  n_owned_ = own.size();

  // 5. The contacts, indexed into the local arrays.
  std::unordered_map<std::int64_t, std::int32_t> index;
  index.reserve(q.size());
  for (std::size_t k = 0; k < q.size(); ++k) index.emplace(q.id[k], static_cast<std::int32_t>(k));
  c.clear();
  std::vector<const ContactRecord*> kept;
  for (const auto& rec : contacts) {
    const auto ia = index.find(rec.id_a), ib = index.find(rec.id_b);
    if (ia == index.end() || ib == index.end())
      throw std::runtime_error(fmt::format("rank {}: contact of particles {} and {} has an end outside this rank's halo "
                                           "({:.3g} m): the halo must exceed the longest contact",
                                           me, rec.id_a, rec.id_b, halo_));
    if (static_cast<std::size_t>(ia->second) >= n_owned_ && static_cast<std::size_t>(ib->second) >= n_owned_) continue;
    c.insert(rec.key, ia->second, ib->second, {rec.f[0], rec.f[1], rec.f[2]}, {rec.f[3], rec.f[4], rec.f[5]}, rec.f[6],
             {rec.f[7], rec.f[8], rec.f[9]});
    kept.push_back(&rec);
  }
  out.resize(kept.size());
  for (std::size_t s = 0; s < kept.size(); ++s) {
    std::size_t field = 0;
    for (const auto& f : kSlotOutputFields) (out.*f.member)[s] = kept[s]->o[field++];
  }
  p = std::move(q);
  std::vector<std::int64_t> counts = comm_.all_gather(std::vector<std::int64_t>{static_cast<std::int64_t>(n_owned_)});
  imbalance_ = dustdem::imbalance(std::vector<long long>(counts.begin(), counts.end()));
  ++redistributions_;
}

void DomainDecomposition::update_ghosts(Particles& p) const {
  if (partners_.empty()) return;
  std::vector<std::vector<double>> out(partners_.size()), in(partners_.size());
  for (std::size_t k = 0; k < partners_.size(); ++k) {
    auto& o = out[k];
    o.reserve(send_[k].size() * kKinematicFields);
    for (const std::int64_t i : send_[k])
      for (std::size_t f = 0; f < kKinematicFields; ++f) o.push_back((p.*kParticleFields[f].member)[static_cast<std::size_t>(i)]);
    in[k].resize(recv_count_[k] * kKinematicFields);
  }
  comm_.exchange(partners_, out, in);
  for (std::size_t k = 0; k < partners_.size(); ++k)
    for (std::size_t g = 0; g < recv_count_[k]; ++g)
      for (std::size_t f = 0; f < kKinematicFields; ++f)
        (p.*kParticleFields[f].member)[recv_begin_[k] + g] = in[k][g * kKinematicFields + f];
}

std::vector<std::pair<std::uint64_t, std::vector<double>>> DomainDecomposition::gather_contacts(const ContactMap& c) const {
  std::vector<std::int64_t> keys;
  std::vector<double> fields;
  for (std::size_t s = 0; s < c.size(); ++s) {
    if (static_cast<std::size_t>(c.a[s]) >= n_owned_) continue;
    keys.push_back(static_cast<std::int64_t>(c.key[s]));
    for (const auto& f : kContactFields) fields.push_back((c.*f.member)[s]);
  }
  const auto all_keys = comm_.all_gather(keys);
  const auto all_fields = comm_.all_gather(fields);
  constexpr std::size_t m = std::size(kContactFields);
  std::vector<std::pair<std::uint64_t, std::vector<double>>> out;
  for (std::size_t k = 0; k < all_keys.size(); ++k)
    out.push_back({static_cast<std::uint64_t>(all_keys[k]), std::vector<double>(all_fields.begin() + static_cast<std::ptrdiff_t>(k * m),
                                                                                all_fields.begin() + static_cast<std::ptrdiff_t>((k + 1) * m))});
  std::sort(out.begin(), out.end());
  return out;
}

void DomainDecomposition::gather_whole(const Particles& p, const ContactMap& c, const SlotOutputs& out, Particles& whole,
                                       ContactMap& whole_c, SlotOutputs& whole_out) const {
  whole = gather_owned(p, false);
  std::unordered_map<std::int64_t, std::int32_t> index;
  for (std::size_t k = 0; k < whole.size(); ++k) index.emplace(whole.id[k], static_cast<std::int32_t>(k));
  std::vector<std::int64_t> keys;
  std::vector<double> fields;
  constexpr std::size_t mc = std::size(kContactFields), mo = std::size(kSlotOutputFields);
  for (std::size_t s = 0; s < c.size(); ++s) {
    if (static_cast<std::size_t>(c.a[s]) >= n_owned_) continue;
    keys.push_back(static_cast<std::int64_t>(c.key[s]));
    for (const auto& f : kContactFields) fields.push_back((c.*f.member)[s]);
    for (const auto& f : kSlotOutputFields) fields.push_back((out.*f.member)[s]);
  }
  const auto all_keys = comm_.gather_to_0(keys);
  const auto all_fields = comm_.gather_to_0(fields);
  std::vector<std::size_t> order(all_keys.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t u, std::size_t v) { return all_keys[u] < all_keys[v]; });
  whole_c.clear();
  whole_out.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t j = order[k];
    const auto key = static_cast<std::uint64_t>(all_keys[j]);
    const double* f = all_fields.data() + j * (mc + mo);
    whole_c.insert(key, index.at(static_cast<std::int64_t>(key >> 32)), index.at(static_cast<std::int64_t>(key & 0xffffffffu)),
                   {f[0], f[1], f[2]}, {f[3], f[4], f[5]}, f[6], {f[7], f[8], f[9]});
    std::size_t q = mc;
    for (const auto& field : kSlotOutputFields) (whole_out.*field.member)[k] = f[q++];
  }
}

Particles DomainDecomposition::gather_owned(const Particles& p, bool everywhere) const {
  std::vector<std::int64_t> ids(p.id.begin(), p.id.begin() + static_cast<std::ptrdiff_t>(n_owned_));
  const auto all_ids = everywhere ? comm_.all_gather(ids) : comm_.gather_to_0(ids);
  Particles whole;
  whole.resize(all_ids.size());
  std::vector<std::size_t> order(all_ids.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t u, std::size_t v) { return all_ids[u] < all_ids[v]; });
  for (std::size_t k = 0; k < order.size(); ++k) whole.id[k] = all_ids[order[k]];
  for (const auto& f : kParticleFields) {
    std::vector<double> mine((p.*f.member).begin(), (p.*f.member).begin() + static_cast<std::ptrdiff_t>(n_owned_));
    const auto all = everywhere ? comm_.all_gather(mine) : comm_.gather_to_0(mine);
    for (std::size_t k = 0; k < order.size(); ++k) (whole.*f.member)[k] = all[order[k]];
  }
  return whole;
}

}  // namespace dustdem
