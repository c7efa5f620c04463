#include "io/checkpoint_file.hpp"

#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "io/atomic_write.hpp"
#include "io/h5.hpp"

namespace dustdem {

namespace {

class Fnv1a {
 public:
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) { h_ ^= p[k]; h_ *= 0x100000001b3ull; }
  }
  template <class T>
  void add(const std::vector<T>& v) { add(v.data(), v.size() * sizeof(T)); }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};

std::vector<double*> particle_columns(Particles& p) {
  return {p.x.data(), p.y.data(), p.z.data(), p.vx.data(), p.vy.data(), p.vz.data(), p.wx.data(), p.wy.data(), p.wz.data(),
          p.qw.data(), p.qx.data(), p.qy.data(), p.qz.data(), p.fx.data(), p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(), p.tz.data()};
}
constexpr std::size_t kParticleColumns = 19;

std::vector<std::vector<double>*> contact_columns(ContactMap& c) {
  return {&c.bax, &c.bay, &c.baz, &c.bbx, &c.bby, &c.bbz, &c.phi, &c.npx, &c.npy, &c.npz};
}
constexpr std::size_t kContactColumns = 10;

// All datasets of a checkpoint as flat vectors, in the order the checksum reads them.
struct Flat {
  std::vector<double> scalars, particles, contacts, slot_outputs, sums, lost, block;
  std::vector<std::int64_t> counters, ids, pairs, candidates, progress;

  std::uint64_t checksum(const std::string& config) const {
    Fnv1a h;
    h.add(scalars); h.add(particles); h.add(contacts); h.add(slot_outputs); h.add(sums); h.add(lost); h.add(block);
    h.add(counters); h.add(ids); h.add(pairs); h.add(candidates); h.add(progress);
    h.add(config.data(), config.size());
    return h.value();
  }
};

Flat flatten(const CheckpointData& d) {
  Flat f;
  EngineState e = d.engine;  // copy: the column helpers take non-const references
  f.scalars = {e.L0, e.t, e.L, e.L_build, e.drift_bound, e.kinetic, e.kinetic_peculiar};
  f.counters = {e.step, e.rebuilds, e.sums.n_positive};
  const std::size_t n = e.particles.size(), nc = e.contacts.size();
  const auto pcols = particle_columns(e.particles);
  f.particles.resize(n * kParticleColumns);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t c = 0; c < kParticleColumns; ++c) f.particles[k * kParticleColumns + c] = pcols[c][k];
  f.ids = e.particles.id;
  const auto ccols = contact_columns(e.contacts);
  f.contacts.resize(nc * kContactColumns);
  f.slot_outputs.resize(nc * EngineState::kSlotOutputs);
  f.pairs.resize(nc * 3);
  for (std::size_t s = 0; s < nc; ++s) {
    for (std::size_t c = 0; c < kContactColumns; ++c) f.contacts[s * kContactColumns + c] = (*ccols[c])[s];
    for (int c = 0; c < EngineState::kSlotOutputs; ++c) f.slot_outputs[s * EngineState::kSlotOutputs + c] = e.slot_outputs[c][s];
    f.pairs[3 * s] = e.contacts.a[s];
    f.pairs[3 * s + 1] = e.contacts.b[s];
    std::int64_t key;
    std::memcpy(&key, &e.contacts.key[s], sizeof key);
    f.pairs[3 * s + 2] = key;
  }
  for (const auto& c : e.candidates) f.candidates.insert(f.candidates.end(), {c.a, c.b});
  f.sums = {e.sums.virial_jkr, e.sums.virial_damp, e.sums.force_jkr, e.sums.force_positive};
  f.lost = {e.lost.damp, e.lost.roll, e.lost.slide, e.lost.twist, e.lost.breaking, e.lost.snap_in};
  f.block = d.block.pack();
  f.progress = {d.next_snapshot, d.timeseries_bytes, d.kinetic_bytes};
  return f;
}

}  // namespace

void write_checkpoint(const std::string& path, const CheckpointData& data) {
  const Flat f = flatten(data);
  write_atomically(path, /*overwrite=*/true, [&](const std::string& tmp) {
    const auto h = h5::File::create(tmp);
    h.write("scalars", f.scalars, 1);
    h.write("counters", f.counters, 1);
    h.write("particles", f.particles, kParticleColumns);
    h.write("ids", f.ids, 1);
    h.write("contacts", f.contacts, kContactColumns);
    h.write("slot_outputs", f.slot_outputs, EngineState::kSlotOutputs);
    h.write("pairs", f.pairs, 3);
    h.write("candidates", f.candidates, 2);
    h.write("sums", f.sums, 1);
    h.write("dissipation", f.lost, 1);
    h.write("block_sums", f.block, 1);
    h.write("progress", f.progress, 1);
    h.set("format", std::string("dustdem-checkpoint"));
    h.set("schema_version", kCheckpointSchemaVersion);
    h.set("program_version", data.program_version);
    h.set("config_json", data.config_json);
    h.set("step", data.engine.step);
    const std::uint64_t sum = f.checksum(data.config_json);
    std::int64_t stored;
    std::memcpy(&stored, &sum, sizeof stored);
    h.set("checksum", stored);
    h.flush();
  });
}

CheckpointData read_checkpoint(const std::string& path) {
  const auto h = h5::File::open_read(path);
  if (!h.has_attribute("format") || h.get_string("format") != "dustdem-checkpoint")
    throw std::runtime_error(fmt::format("{}: not a dustdem checkpoint", path));
  const auto version = h.get_int("schema_version");
  if (version != kCheckpointSchemaVersion) {
    const std::string writer = h.has_attribute("program_version") ? h.get_string("program_version") : "unknown";
    throw CheckpointSchemaError(fmt::format("{}: checkpoint schema_version {} (written by dustdem {}) is not supported: this dustdem "
                                            "reads schema {}; resume the run with the dustdem that wrote it",
                                            path, version, writer, kCheckpointSchemaVersion));
  }
  Flat f;
  std::size_t n = 0, nc = 0, ncand = 0;
  f.scalars = h.read_doubles("scalars", 1);
  f.counters = h.read_int64s("counters", 1);
  f.particles = h.read_doubles("particles", kParticleColumns, &n);
  f.ids = h.read_int64s("ids", 1);
  f.contacts = h.read_doubles("contacts", kContactColumns, &nc);
  f.slot_outputs = h.read_doubles("slot_outputs", EngineState::kSlotOutputs);
  f.pairs = h.read_int64s("pairs", 3);
  f.candidates = h.read_int64s("candidates", 2, &ncand);
  f.sums = h.read_doubles("sums", 1);
  f.lost = h.read_doubles("dissipation", 1);
  f.block = h.read_doubles("block_sums", 1);
  f.progress = h.read_int64s("progress", 1);
  CheckpointData d;
  d.config_json = h.get_string("config_json");
  d.program_version = h.get_string("program_version");
  const std::uint64_t sum = f.checksum(d.config_json);
  std::int64_t expected;
  std::memcpy(&expected, &sum, sizeof expected);
  if (h.get_int("checksum") != expected) throw std::runtime_error(fmt::format("{}: checksum mismatch (corrupt checkpoint)", path));
  if (f.scalars.size() != 7 || f.counters.size() != 3 || f.ids.size() != n || f.slot_outputs.size() != nc * EngineState::kSlotOutputs ||
      f.pairs.size() != nc * 3 || f.sums.size() != 4 || f.lost.size() != 6 || f.progress.size() != 3)
    throw std::runtime_error(fmt::format("{}: inconsistent dataset sizes", path));

  EngineState& e = d.engine;
  e.L0 = f.scalars[0]; e.t = f.scalars[1]; e.L = f.scalars[2]; e.L_build = f.scalars[3]; e.drift_bound = f.scalars[4]; e.kinetic = f.scalars[5];
  e.kinetic_peculiar = f.scalars[6];
  e.step = f.counters[0]; e.rebuilds = f.counters[1]; e.sums.n_positive = f.counters[2];
  e.particles.resize(n);
  const auto pcols = particle_columns(e.particles);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t c = 0; c < kParticleColumns; ++c) pcols[c][k] = f.particles[k * kParticleColumns + c];
  e.particles.id = f.ids;
  auto ccols = contact_columns(e.contacts);
  for (auto* col : ccols) col->resize(nc);
  for (auto& v : e.slot_outputs) v.resize(nc);
  e.contacts.a.resize(nc); e.contacts.b.resize(nc); e.contacts.key.resize(nc);
  for (std::size_t s = 0; s < nc; ++s) {
    for (std::size_t c = 0; c < kContactColumns; ++c) (*ccols[c])[s] = f.contacts[s * kContactColumns + c];
    for (int c = 0; c < EngineState::kSlotOutputs; ++c) e.slot_outputs[c][s] = f.slot_outputs[s * EngineState::kSlotOutputs + c];
    e.contacts.a[s] = static_cast<std::int32_t>(f.pairs[3 * s]);
    e.contacts.b[s] = static_cast<std::int32_t>(f.pairs[3 * s + 1]);
    std::memcpy(&e.contacts.key[s], &f.pairs[3 * s + 2], sizeof(std::uint64_t));
  }
  for (std::size_t k = 0; k < ncand; ++k)
    e.candidates.push_back({static_cast<std::int32_t>(f.candidates[2 * k]), static_cast<std::int32_t>(f.candidates[2 * k + 1])});
  e.sums.virial_jkr = f.sums[0]; e.sums.virial_damp = f.sums[1]; e.sums.force_jkr = f.sums[2]; e.sums.force_positive = f.sums[3];
  e.lost = {f.lost[0], f.lost[1], f.lost[2], f.lost[3], f.lost[4], f.lost[5]};
  d.block = BlockSums::unpack(f.block);
  d.next_snapshot = f.progress[0];
  d.timeseries_bytes = f.progress[1];
  d.kinetic_bytes = f.progress[2];
  return d;
}

}  // namespace dustdem
