// One field table per record (issue: the engine as a house): the checkpoint is written and
// read by name from the tables, a missing or foreign dataset names itself, and the time-series
// header and row values come from one table so they cannot get out of step.
#include <doctest/doctest.h>

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "aggregate/aggregate.hpp"
#include "io/checkpoint_file.hpp"
#include "io/h5.hpp"
#include "io/timeseries_csv.hpp"
#include "quaternion.hpp"
#include "run/run_config.hpp"
#include "run/block_averager.hpp"
#include "h5_surgery.hpp"
#include "test_paths.hpp"

using namespace dustdem;

namespace {

CheckpointData small_checkpoint() {
  SimulationConfig cfg;
  cfg.cv = 1e-5;
  cfg.kn = 0.1;
  const Aggregate agg = generate_aggregate(AggregateType::Bcca, 64, 3, cfg.material.r1);
  Simulation sim(cfg, agg.positions, agg.bonds);
  sim.run(50);
  CheckpointData d;
  d.engine = sim.export_state();
  d.block.samples = 7;
  d.block.P_jkr = 1.25;
  d.next_snapshot = 2;
  d.timeseries_bytes = 123;
  d.kinetic_bytes = 45;
  d.config_json = "{}";
  d.program_version = "test";
  return d;
}

// Opens a checkpoint with the HDF5 C API to damage its layout (not its values), then seals the
// damaged file again as dustdem would (io/file_seal.hpp), so the damage reaches the reader.
struct RawFile {
  explicit RawFile(const std::string& p) : path(p), id(H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {}
  ~RawFile() {
    H5Fclose(id);
    surgery::reseal(path);
  }
  void remove(const char* name) const { H5Ldelete(id, name, H5P_DEFAULT); }
  void add(const char* name) const {
    const hsize_t dims[1] = {1};
    const double v = 0;
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    const hid_t set = H5Dcreate2(id, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v);
    H5Dclose(set);
    H5Sclose(space);
  }
  std::string path;
  hid_t id;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

}  // namespace

TEST_CASE("checkpoint: every field of every table round-trips by name") {
  const auto dir = test_dir("records_roundtrip");
  const CheckpointData d = small_checkpoint();
  write_checkpoint(dir + "/c.h5", d);
  const CheckpointData r = read_checkpoint(dir + "/c.h5");
  const EngineState &a = d.engine, &b = r.engine;
  REQUIRE(a.particles.size() == b.particles.size());
  REQUIRE(a.contacts.size() > 0);
  for (const auto& f : kParticleFields) CHECK_MESSAGE(a.particles.*f.member == b.particles.*f.member, f.name);
  CHECK(a.particles.id == b.particles.id);
  for (const auto& f : kContactFields) CHECK_MESSAGE(a.contacts.*f.member == b.contacts.*f.member, f.name);
  CHECK(a.contacts.a == b.contacts.a);
  CHECK(a.contacts.b == b.contacts.b);
  CHECK(a.contacts.key == b.contacts.key);  // recomputed from the ids
  for (const auto& f : kSlotOutputFields) CHECK_MESSAGE(a.slot_outputs.*f.member == b.slot_outputs.*f.member, f.name);
  for (const auto& f : kEngineScalarFields) CHECK_MESSAGE(a.*f.member == b.*f.member, f.name);
  for (const auto& f : kEngineCounterFields) CHECK_MESSAGE(a.*f.member == b.*f.member, f.name);
  for (const auto& f : kStepSumFields) CHECK_MESSAGE(a.sums.*f.member == b.sums.*f.member, f.name);
  CHECK(a.sums.n_positive == b.sums.n_positive);
  for (const auto& f : kDissipationFields) CHECK_MESSAGE(a.lost.*f.member == b.lost.*f.member, f.name);
  CHECK(r.block.samples == 7);
  CHECK(r.block.P_jkr == 1.25);
  CHECK(r.next_snapshot == 2);
  CHECK(r.timeseries_bytes == 123);
  CHECK(r.kinetic_bytes == 45);
  CHECK(a.candidates.size() == b.candidates.size());
}

TEST_CASE("checkpoint: a missing or an unexpected dataset is an error naming it") {
  const auto dir = test_dir("records_layout");
  const CheckpointData d = small_checkpoint();
  write_checkpoint(dir + "/missing.h5", d);
  RawFile(dir + "/missing.h5").remove("particles/vy");
  CHECK_THROWS_WITH(read_checkpoint(dir + "/missing.h5"), doctest::Contains("missing dataset 'particles/vy'"));
  write_checkpoint(dir + "/extra.h5", d);
  RawFile(dir + "/extra.h5").add("contacts/age");
  CHECK_THROWS_WITH(read_checkpoint(dir + "/extra.h5"), doctest::Contains("unexpected dataset 'contacts/age'"));
  write_checkpoint(dir + "/extra_group.h5", d);
  RawFile(dir + "/extra_group.h5").add("velocities");
  CHECK_THROWS_WITH(read_checkpoint(dir + "/extra_group.h5"), doctest::Contains("unexpected dataset 'velocities'"));
  write_checkpoint(dir + "/short.h5", d);
  {
    RawFile f(dir + "/short.h5");
    f.remove("slot_outputs/F_jkr");
    f.add("slot_outputs/F_jkr");  // one row instead of one per contact
  }
  CHECK_THROWS_WITH(read_checkpoint(dir + "/short.h5"), doctest::Contains("'slot_outputs/F_jkr' has 1 rows"));
}

TEST_CASE("a schema-3 checkpoint of dustdem 0.5.14 is read, its pointers turned into the lab frame, and continues its run") {
  // tests/data/schema3_ckpt_{300,400}.h5, written by dustdem 0.5.14 (orientations per particle,
  // body-frame contact pointers): `dustdem aggregate --n 64 --seed 3 -o agg64.h5`, `dustdem
  // compress agg64.h5 -o run --cv 1e-5 --kn 0.1 --max-steps 300 --snapshot-phi "" --threads 1`,
  // then `dustdem resume run --max-steps 400`.
  const std::string data = DUSTDEM_TEST_DATA;
  CheckpointData d = read_checkpoint(data + "/schema3_ckpt_300.h5");
  const ContactMap& c = d.engine.contacts;
  REQUIRE(c.size() > 50);
  // The pointers are the stored body-frame ones turned by the stored orientations, n = R(q) b.
  const auto h = h5::File::open_read(data + "/schema3_ckpt_300.h5");
  const auto col = [&](const char* name) { return h.read_doubles(name, 1); };
  const auto qw = col("particles/qw"), qx = col("particles/qx"), qy = col("particles/qy"), qz = col("particles/qz");
  const auto bax = col("contacts/body_ax"), bay = col("contacts/body_ay"), baz = col("contacts/body_az");
  const auto bbx = col("contacts/body_bx"), bby = col("contacts/body_by"), bbz = col("contacts/body_bz");
  const auto ia = h.read_int64s("contacts/index_a", 1), ib = h.read_int64s("contacts/index_b", 1);
  const auto q_of = [&](std::int64_t i) { const auto k = static_cast<std::size_t>(i); return Quat{qw[k], qx[k], qy[k], qz[k]}; };
  double worst = 0, turned = 0;
  for (std::size_t s = 0; s < c.size(); ++s) {
    const Vec3 na = rotate_vector(q_of(ia[s]), {bax[s], bay[s], baz[s]}), nb = rotate_vector(q_of(ib[s]), {bbx[s], bby[s], bbz[s]});
    worst = std::max({worst, norm(na - Vec3{c.pax[s], c.pay[s], c.paz[s]}), norm(nb - Vec3{c.pbx[s], c.pby[s], c.pbz[s]})});
    turned = std::max(turned, norm(na - Vec3{bax[s], bay[s], baz[s]}));
  }
  CHECK(worst < 1e-15);
  CHECK(turned > 1e-4);  // the orientations are not the identity: the test can tell
  // 0.6.0 continues 0.5.14's run: 100 steps from step 300 land where 0.5.14 stood at step 400,
  // to round-off (the two compute the same model with other operations).
  const CheckpointData later = read_checkpoint(data + "/schema3_ckpt_400.h5");
  Simulation sim(RunConfig::from_json(d.config_json, "schema3_ckpt_300.h5").simulation(), std::move(d.engine));
  sim.run(100);
  const EngineState now = sim.export_state();
  const Particles &p = now.particles, &want = later.engine.particles;
  REQUIRE(p.size() == want.size());
  REQUIRE(now.step == later.engine.step);
  const double r1 = RunConfig::from_json(later.config_json, "schema3_ckpt_400.h5").material.radius;
  double dx = 0, dw = 0, w_scale = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    std::size_t j = 0;
    while (want.id[j] != p.id[k]) ++j;
    dx = std::max(dx, norm(Vec3{p.x[k] - want.x[j], p.y[k] - want.y[j], p.z[k] - want.z[j]}));
    dw = std::max(dw, norm(Vec3{p.wx[k] - want.wx[j], p.wy[k] - want.wy[j], p.wz[k] - want.wz[j]}));
    w_scale = std::max(w_scale, norm(Vec3{want.wx[j], want.wy[j], want.wz[j]}));
  }
  CHECK(dx < 1e-13 * r1);  // measured 4.5e-15 r1
  CHECK(dw < 1e-10 * w_scale);  // measured 1.3e-12
  double dn = 0;
  ContactMap b = later.engine.contacts;
  b.rehash();  // a map read from a file has no key index yet
  REQUIRE(b.size() == now.contacts.size());
  for (std::size_t s = 0; s < now.contacts.size(); ++s) {
    const ContactMap& a = now.contacts;
    const std::int64_t t = b.find(a.key[s]);
    REQUIRE(t >= 0);
    const auto u = static_cast<std::size_t>(t);
    dn = std::max(dn, norm(Vec3{a.pax[s] - b.pax[u], a.pay[s] - b.pay[u], a.paz[s] - b.paz[u]}));
  }
  MESSAGE("0.6.0 against 0.5.14 after 100 steps: |dx| " << dx / r1 << " r1, |dω| " << dw / w_scale << " of max |ω|, |dn| " << dn);
  CHECK(dn < 1e-13);  // measured 3.5e-15
  // A schema-3 file without its orientations cannot be turned: refused, naming the dataset.
  const auto dir = test_dir("records_schema3");
  const std::string copy = dir + "/no_q.h5";
  std::filesystem::copy_file(data + "/schema3_ckpt_300.h5", copy, std::filesystem::copy_options::overwrite_existing);
  RawFile(copy).remove("particles/qw");
  CHECK_THROWS_WITH(read_checkpoint(copy), doctest::Contains("missing dataset 'particles/qw'"));
}

TEST_CASE("field tables: names are unique within each record") {
  const auto unique = [](const auto& table) {
    std::set<std::string_view> seen;
    for (const auto& f : table) if (!seen.insert(f.name).second) return false;
    return true;
  };
  CHECK(unique(kParticleFields));
  CHECK(unique(kContactFields));
  CHECK(unique(kSlotOutputFields));
  CHECK(unique(kTimeSeriesColumns));
  CHECK(unique(kKineticPressureColumns));
  CHECK(unique(kBlockSumFields));
}

TEST_CASE("time series: the header written is the table, and each column holds its own member") {
  const auto dir = test_dir("records_timeseries");
  TimeSeriesRow row{};
  double v = 1;
  for (const auto& c : kTimeSeriesColumns) row.*c.member = v++;  // a distinct value per column
  for (const auto& c : kKineticPressureColumns) if (row.*c.member == 0) row.*c.member = v++;
  {
    auto csv = TimeSeriesCsv::create(dir + "/timeseries.csv", column_names(kTimeSeriesColumns));
    csv.append(column_values(kTimeSeriesColumns, row));
    auto kin = TimeSeriesCsv::create(dir + "/kinetic_pressure.csv", column_names(kKineticPressureColumns));
    kin.append(column_values(kKineticPressureColumns, row));
  }
  const auto check = [&](const std::string& path, const auto& table) {
    std::stringstream text(slurp(path));
    std::string header, values;
    std::getline(text, header);
    std::getline(text, values);
    const auto names = split(header), numbers = split(values);
    REQUIRE(names.size() == std::size(table));
    REQUIRE(numbers.size() == names.size());
    for (std::size_t k = 0; k < names.size(); ++k) {
      CHECK(names[k] == table[k].name);
      CHECK_MESSAGE(std::stod(numbers[k]) == row.*table[k].member, names[k]);
    }
  };
  check(dir + "/timeseries.csv", kTimeSeriesColumns);
  check(dir + "/kinetic_pressure.csv", kKineticPressureColumns);
  // The documented header of timeseries.csv (README "Run directory").
  const std::string readme = slurp(std::string(DUSTDEM_SOURCE_DIR) + "/README.md");
  for (const auto& c : kTimeSeriesColumns) CHECK_MESSAGE(readme.find(std::string(c.name)) != std::string::npos, c.name);
}
