#include "io/checkpoint_file.hpp"

#include <algorithm>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "io/atomic_write.hpp"
#include "io/fnv1a.hpp"
#include "io/h5.hpp"
#include "quaternion.hpp"

namespace dustdem {

namespace {

std::string path_in(std::string_view group, std::string_view name) { return fmt::format("{}/{}", group, name); }

// Writes datasets and feeds each one to the checksum, in the order written.
class Writer {
 public:
  Writer(const h5::File& h, Fnv1a& sum) : h_(h), sum_(sum) {}
  template <class T, class A>
  void write(const std::string& name, const std::vector<T, A>& v, std::size_t cols = 1) {
    h_.write(name, v, cols);
    sum_.add(v);
  }
  // One dataset per field of a record's table: column arrays, or length-1 scalars.
  template <class R, class Array>
  void columns(std::string_view group, const R& rec, std::span<const Field<R, Array>> table) {
    for (const auto& f : table) write(path_in(group, f.name), rec.*f.member);
  }
  template <class R, class T>
  void scalars(std::string_view group, const R& rec, std::span<const Field<R, T>> table) {
    for (const auto& f : table) write(path_in(group, f.name), std::vector<T>{rec.*f.member});
  }

 private:
  const h5::File& h_;
  Fnv1a& sum_;
};

// Reads datasets by name, checks their lengths, feeds the checksum in the writer's order.
class Reader {
 public:
  Reader(const h5::File& h, Fnv1a& sum, std::int64_t schema) : h_(h), sum_(sum), schema_(schema) {}
  template <class T>
  std::vector<T> read(const std::string& name, std::size_t cols = 1) {
    std::vector<T> v;
    if constexpr (std::is_same_v<T, double>) v = h_.read_doubles(name, cols);
    else v = h_.read_int64s(name, cols);
    sum_.add(v);
    return v;
  }
  template <class T>
  std::vector<T> read_rows(const std::string& name, std::size_t rows, std::size_t cols = 1) {
    auto v = read<T>(name, cols);
    if (v.size() != rows * cols)
      throw std::runtime_error(fmt::format("{}: dataset '{}' has {} rows, expected {}", h_.path(), name, v.size() / cols, rows));
    return v;
  }
  // Reads every column of a table; all must have the same length, which is returned.
  template <class R, class Array>
  std::size_t columns(std::string_view group, R& rec, std::span<const Field<R, Array>> table,
                      std::vector<std::string> also = {}) {
    using T = typename Array::value_type;
    auto names = names_of(table);
    names.insert(names.end(), also.begin(), also.end());
    expect_exactly(group, names);
    std::size_t rows = 0;
    for (const auto& f : table) {
      const std::string name = path_in(group, f.name);
      const std::vector<T> v = &f == table.data() ? read<T>(name) : read_rows<T>(name, rows);
      (rec.*f.member).assign(v.begin(), v.end());
      rows = (rec.*f.member).size();
    }
    return rows;
  }
  template <class R, class T>
  void scalars(std::string_view group, R& rec, std::span<const Field<R, T>> table, std::vector<std::string> also = {}) {
    auto names = names_of(table);
    names.insert(names.end(), also.begin(), also.end());
    expect_exactly(group, names);
    for (const auto& f : table) rec.*f.member = read_rows<T>(path_in(group, f.name), 1)[0];
  }
  // The group holds exactly these datasets (a missing or a foreign one names itself).
  void expect_exactly(std::string_view group, std::vector<std::string> names) const {
    const auto present = h_.list(std::string(group));
    const auto full = [&](const std::string& n) { return group == "/" ? n : path_in(group, n); };
    for (const auto& n : names)
      if (std::find(present.begin(), present.end(), n) == present.end())
        throw std::runtime_error(fmt::format("{}: missing dataset '{}'", h_.path(), full(n)));
    for (const auto& n : present)
      if (std::find(names.begin(), names.end(), n) == names.end())
        throw std::runtime_error(fmt::format("{}: unexpected dataset '{}' (not in schema {})", h_.path(), full(n), schema_));
  }

 private:
  template <class Table>
  static std::vector<std::string> names_of(const Table& table) {
    std::vector<std::string> out;
    for (const auto& f : table) out.emplace_back(f.name);
    return out;
  }
  const h5::File& h_;
  Fnv1a& sum_;
  std::int64_t schema_;  // the file's, for the messages
};

constexpr const char* kGroups[] = {"particles", "contacts", "slot_outputs", "scalars", "counters",
                                   "sums",      "dissipation", "block_sums", "progress"};

std::vector<std::int64_t> widen(const std::vector<std::int32_t>& v) { return {v.begin(), v.end()}; }

// Every dataset in one fixed order: the checksum depends on it.
void write_all(Writer& w, const CheckpointData& d) {
  const EngineState& e = d.engine;
  w.columns<Particles, DoubleArray>("particles", e.particles, kParticleFields);
  w.write("particles/id", e.particles.id);
  w.columns<ContactMap, DoubleArray>("contacts", e.contacts, kContactFields);
  w.write("contacts/index_a", widen(e.contacts.a));
  w.write("contacts/index_b", widen(e.contacts.b));
  w.columns<SlotOutputs, DoubleArray>("slot_outputs", e.slot_outputs, kSlotOutputFields);
  std::vector<std::int64_t> cand;
  for (const auto& c : e.candidates) cand.insert(cand.end(), {c.a, c.b});
  w.write("candidates", cand, 2);
  w.scalars<EngineState, double>("scalars", e, kEngineScalarFields);
  w.scalars<EngineState, std::int64_t>("counters", e, kEngineCounterFields);
  w.scalars<StepSums, double>("sums", e.sums, kStepSumFields);
  w.scalars<StepSums, std::int64_t>("sums", e.sums, kStepSumCounterFields);
  w.scalars<Dissipation, double>("dissipation", e.lost, kDissipationFields);
  w.scalars<BlockSums, std::int64_t>("block_sums", d.block, kBlockSumCounterFields);
  w.scalars<BlockSums, double>("block_sums", d.block, kBlockSumFields);
  w.scalars<CheckpointData, std::int64_t>("progress", d, kCheckpointProgressFields);
}

std::vector<std::int32_t> narrow_indices(const std::vector<std::int64_t>& v, std::size_t n, const std::string& where) {
  std::vector<std::int32_t> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= n)
      throw std::runtime_error(fmt::format("{}: entry {} = {} names no particle (there are {})", where, k, v[k], n));
    out[k] = static_cast<std::int32_t>(v[k]);
  }
  return out;
}

template <class R, class T>
std::vector<std::string> names_in(std::span<const Field<R, T>> table) {
  std::vector<std::string> out;
  for (const auto& f : table) out.emplace_back(f.name);
  return out;
}

// Schema 3 (dustdem ≤ 0.5.14) also kept an orientation per particle, read after ω, and the
// contact pointers in the body frames, under body_*; the orientations serve only to turn those
// pointers into the lab frame.
struct OrientedParticles : Particles {
  DoubleArray qw, qx, qy, qz;  // body -> lab
};
using OrientedParticleField = Field<OrientedParticles, DoubleArray>;
std::vector<OrientedParticleField> oriented_particle_fields() {
  std::vector<OrientedParticleField> out;
  for (const auto& f : kParticleFields) {
    out.push_back({f.name, f.unit, static_cast<DoubleArray OrientedParticles::*>(f.member)});
    if (f.name == "wz")
      for (const OrientedParticleField& q : {OrientedParticleField{"qw", "1", &OrientedParticles::qw}, OrientedParticleField{"qx", "1", &OrientedParticles::qx},
                                             OrientedParticleField{"qy", "1", &OrientedParticles::qy}, OrientedParticleField{"qz", "1", &OrientedParticles::qz}})
        out.push_back(q);
  }
  return out;
}

// Schema 3's contact fields: kContactFields with the pointers under their old names, body_*.
std::vector<ContactField> body_pointer_contact_fields() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& f : kContactFields) {
      std::string name(f.name);
      if (name.starts_with("pointer_")) name.replace(0, std::string_view("pointer_").size(), "body_");
      out.push_back(name);
    }
    return out;
  }();
  std::vector<ContactField> out(std::begin(kContactFields), std::end(kContactFields));
  for (std::size_t k = 0; k < out.size(); ++k) out[k].name = names[k];
  return out;
}

// Schema 3 stored b = R(q)ᵀ n for each end; the lab-frame pointer is n = R(q) b.
void turn_body_pointers_to_lab(ContactMap& c, const OrientedParticles& p) {
  for (std::size_t s = 0; s < c.size(); ++s) {
    const std::int32_t a = c.a[s], b = c.b[s];
    const Vec3 na = rotate_vector({p.qw[a], p.qx[a], p.qy[a], p.qz[a]}, {c.pax[s], c.pay[s], c.paz[s]});
    const Vec3 nb = rotate_vector({p.qw[b], p.qx[b], p.qy[b], p.qz[b]}, {c.pbx[s], c.pby[s], c.pbz[s]});
    c.pax[s] = na.x; c.pay[s] = na.y; c.paz[s] = na.z;
    c.pbx[s] = nb.x; c.pby[s] = nb.y; c.pbz[s] = nb.z;
  }
}

// The mirror of write_all, dataset for dataset.
void read_all(Reader& r, CheckpointData& d, const std::string& path, std::int64_t version) {
  EngineState& e = d.engine;
  const bool body_frame = version == kBodyPointerSchemaVersion;
  OrientedParticles oriented;  // schema 3 only
  std::size_t n = 0;
  if (body_frame) {
    n = r.columns<OrientedParticles, DoubleArray>("particles", oriented, oriented_particle_fields(), {"id"});
    e.particles = std::move(static_cast<Particles&>(oriented));  // the orientations stay behind
  } else {
    n = r.columns<Particles, DoubleArray>("particles", e.particles, kParticleFields, {"id"});
  }
  e.particles.id = r.read_rows<std::int64_t>("particles/id", n);
  const std::vector<ContactField> contact_fields =
      body_frame ? body_pointer_contact_fields() : std::vector<ContactField>(std::begin(kContactFields), std::end(kContactFields));
  const std::size_t nc = r.columns<ContactMap, DoubleArray>("contacts", e.contacts, contact_fields, {"index_a", "index_b"});
  e.contacts.a = narrow_indices(r.read_rows<std::int64_t>("contacts/index_a", nc), n, path + ": contacts/index_a");
  e.contacts.b = narrow_indices(r.read_rows<std::int64_t>("contacts/index_b", nc), n, path + ": contacts/index_b");
  e.contacts.key.resize(nc);
  for (std::size_t s = 0; s < nc; ++s) e.contacts.key[s] = pair_key(e.particles.id[e.contacts.a[s]], e.particles.id[e.contacts.b[s]]);
  const std::size_t ns = r.columns<SlotOutputs, DoubleArray>("slot_outputs", e.slot_outputs, kSlotOutputFields);
  if (ns != nc) throw std::runtime_error(fmt::format("{}: slot_outputs have {} rows for {} contacts", path, ns, nc));
  e.slot_outputs.broken.assign(nc, 0);
  const auto cand = r.read<std::int64_t>("candidates", 2);
  const auto cand_index = narrow_indices(cand, n, path + ": candidates");
  for (std::size_t k = 0; k + 1 < cand_index.size(); k += 2) e.candidates.push_back({cand_index[k], cand_index[k + 1]});
  r.scalars<EngineState, double>("scalars", e, kEngineScalarFields);
  r.scalars<EngineState, std::int64_t>("counters", e, kEngineCounterFields);
  const auto sum_counters = names_in<StepSums, std::int64_t>(kStepSumCounterFields);
  const auto sum_values = names_in<StepSums, double>(kStepSumFields);
  r.scalars<StepSums, double>("sums", e.sums, kStepSumFields, sum_counters);
  r.scalars<StepSums, std::int64_t>("sums", e.sums, kStepSumCounterFields, sum_values);
  r.scalars<Dissipation, double>("dissipation", e.lost, kDissipationFields);
  const auto block_values = names_in<BlockSums, double>(kBlockSumFields);
  const auto block_counters = names_in<BlockSums, std::int64_t>(kBlockSumCounterFields);
  r.scalars<BlockSums, std::int64_t>("block_sums", d.block, kBlockSumCounterFields, block_values);
  r.scalars<BlockSums, double>("block_sums", d.block, kBlockSumFields, block_counters);
  r.scalars<CheckpointData, std::int64_t>("progress", d, kCheckpointProgressFields);
  if (body_frame) turn_body_pointers_to_lab(e.contacts, oriented);
}

}  // namespace

void write_checkpoint(const std::string& path, const CheckpointData& data) {
  write_atomically(path, /*overwrite=*/true, [&](const std::string& tmp) {
    const auto h = h5::File::create(tmp);
    for (const char* g : kGroups) h.create_group(g);
    Fnv1a sum;
    Writer w(h, sum);
    write_all(w, data);
    sum.add(data.config_json.data(), data.config_json.size());
    h.set("format", std::string("dustdem-checkpoint"));
    h.set("schema_version", kCheckpointSchemaVersion);
    h.set("program_version", data.program_version);
    h.set("config_json", data.config_json);
    h.set("step", data.engine.step);
    h.set("checksum", sum.value());
    h.flush();
  });
}

CheckpointData read_checkpoint(const std::string& path) {
  const auto h = h5::File::open_read(path);
  if (!h.has_attribute("format") || h.get_string("format") != "dustdem-checkpoint")
    throw std::runtime_error(fmt::format("{}: not a dustdem checkpoint", path));
  const auto version = h.get_int("schema_version");
  if (version != kCheckpointSchemaVersion && version != kBodyPointerSchemaVersion) {
    const std::string writer = h.has_attribute("program_version") ? h.get_string("program_version") : "unknown";
    throw CheckpointSchemaError(fmt::format("{}: checkpoint schema_version {} (written by dustdem {}) is not supported: this dustdem "
                                            "reads schemas {} and {}; resume the run with the dustdem that wrote it",
                                            path, version, writer, kBodyPointerSchemaVersion, kCheckpointSchemaVersion));
  }
  std::vector<std::string> groups(std::begin(kGroups), std::end(kGroups));
  groups.emplace_back("candidates");
  Fnv1a sum;
  Reader r(h, sum, version);
  r.expect_exactly("/", groups);
  CheckpointData d;
  read_all(r, d, path, version);
  d.config_json = h.get_string("config_json");
  d.program_version = h.get_string("program_version");
  sum.add(d.config_json.data(), d.config_json.size());
  if (h.get_int("checksum") != sum.value()) throw std::runtime_error(fmt::format("{}: checksum mismatch (corrupt checkpoint)", path));
  return d;
}

}  // namespace dustdem
