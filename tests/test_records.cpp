// One field table per record (issue: the engine as a house): the checkpoint is written and
// read by name from the tables, a missing or foreign dataset names itself, and the time-series
// header and row values come from one table so they cannot get out of step.
#include <doctest/doctest.h>

#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "aggregate/aggregate.hpp"
#include "io/checkpoint_file.hpp"
#include "io/timeseries_csv.hpp"
#include "quaternion.hpp"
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
  void rename(const std::string& from, const std::string& to) const { H5Lmove(id, from.c_str(), id, to.c_str(), H5P_DEFAULT, H5P_DEFAULT); }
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

TEST_CASE("checkpoint schema 3 (body-frame pointers) is read, its pointers turned into the lab frame") {
  // Schema 3 stored b = R(q)ᵀ n under contacts/body_*. Such a file is made here from a schema-4
  // one: the lab pointers replaced by their body-frame forms under random orientations, the
  // datasets renamed, the schema set to 3 (the checksum covers values, not names).
  const auto dir = test_dir("records_schema3");
  CheckpointData d = small_checkpoint();
  Particles& p = d.engine.particles;
  ContactMap& c = d.engine.contacts;
  REQUIRE(c.size() > 10);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Quat q = normalized(Quat{g(rng), g(rng), g(rng), g(rng)});
    p.qw[k] = q.w; p.qx[k] = q.x; p.qy[k] = q.y; p.qz[k] = q.z;
  }
  CheckpointData body = d;
  for (std::size_t s = 0; s < c.size(); ++s) {
    const auto end = [&](std::int32_t i, DoubleArray& x, DoubleArray& y, DoubleArray& z) {
      const Vec3 b = rotate_vector_inverse({p.qw[i], p.qx[i], p.qy[i], p.qz[i]}, {x[s], y[s], z[s]});
      x[s] = b.x; y[s] = b.y; z[s] = b.z;
    };
    ContactMap& bc = body.engine.contacts;
    end(c.a[s], bc.pax, bc.pay, bc.paz);
    end(c.b[s], bc.pbx, bc.pby, bc.pbz);
  }
  const std::string old = dir + "/schema3.h5";
  write_checkpoint(old, body);
  {
    RawFile f(old);
    for (const char* v : {"ax", "ay", "az", "bx", "by", "bz"})
      f.rename(std::string("contacts/pointer_") + v, std::string("contacts/body_") + v);
  }
  surgery::set_int_attribute(old, "schema_version", 3);
  const CheckpointData r = read_checkpoint(old);
  const ContactMap& rc = r.engine.contacts;
  REQUIRE(rc.size() == c.size());
  double worst = 0;
  for (const auto f : {&ContactMap::pax, &ContactMap::pay, &ContactMap::paz, &ContactMap::pbx, &ContactMap::pby, &ContactMap::pbz})
    for (std::size_t s = 0; s < c.size(); ++s) worst = std::max(worst, std::fabs((rc.*f)[s] - (c.*f)[s]));
  CHECK(worst < 4e-15);  // a rotation there and back: a few ulps (unturned, the gap is ~1)
  CHECK(rc.phi == c.phi);
  CHECK(r.engine.particles.qw == p.qw);
  // Schema 3 with schema 4's names, and schema 4 with schema 3's: each a missing dataset.
  const std::string mixed = dir + "/mixed.h5";
  write_checkpoint(mixed, d);
  surgery::set_int_attribute(mixed, "schema_version", 3);
  CHECK_THROWS_WITH(read_checkpoint(mixed), doctest::Contains("missing dataset 'contacts/body_ax'"));
  surgery::set_int_attribute(old, "schema_version", 4);
  CHECK_THROWS_WITH(read_checkpoint(old), doctest::Contains("missing dataset 'contacts/pointer_ax'"));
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
