// Production runs: time series, snapshots, checkpoint-restart (issue: production runs).
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "aggregate/aggregate.hpp"
#include "aggregate/structure.hpp"
#include "io/aggregate_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/h5.hpp"
#include "io/snapshot_file.hpp"
#include "analysis/analyze_run.hpp"
#include "analysis/snapshot_structure.hpp"
#include "run/production_run.hpp"
#include "test_paths.hpp"

using namespace dustdem;
namespace fs = std::filesystem;

namespace {

std::string make_aggregate(const std::string& dir, std::int64_t n, std::uint64_t seed) {
  AggregateFile f;
  f.aggregate = generate_aggregate(AggregateType::Bcca, n, seed, 1e-7);
  f.material = Material::preset("ice");
  f.report = structure_report(f.aggregate);
  f.program_version = "test";
  const std::string path = dir + "/agg.h5";
  write_aggregate_file(path, f, true);
  return path;
}

RunConfig small_run(const std::string& agg, const std::string& run_dir) {
  RunConfig c;
  c.aggregate = agg;
  c.run_dir = run_dir;
  c.material = Material::preset("ice");
  c.cv = 1e-4;
  c.kn = 0.1;
  c.average_window_tc = 20;  // 200 steps per row
  c.phi_stop = 0.7;  // below kPhiMax; the runs stop at max_steps long before
  c.progress_seconds = 1e9;
  c.checkpoint_minutes = 1e9;
  c.snapshot_phi = {0.02};
  c.program_version = "test";
  return c;
}


bool same_state(const EngineState& a, const EngineState& b) {
  const Particles &p = a.particles, &q = b.particles;
  bool same = p.size() == q.size() && a.step == b.step && a.t == b.t && a.contacts.size() == b.contacts.size();
  for (std::size_t k = 0; same && k < p.size(); ++k)
    same = p.id[k] == q.id[k] && p.x[k] == q.x[k] && p.y[k] == q.y[k] && p.z[k] == q.z[k] && p.vx[k] == q.vx[k] &&
           p.vy[k] == q.vy[k] && p.vz[k] == q.vz[k] && p.wx[k] == q.wx[k] && p.wz[k] == q.wz[k] && p.fx[k] == q.fx[k];
  for (std::size_t s = 0; same && s < a.contacts.size(); ++s)
    same = a.contacts.key[s] == b.contacts.key[s] && a.contacts.phi[s] == b.contacts.phi[s] && a.contacts.pax[s] == b.contacts.pax[s] &&
           a.contacts.pbz[s] == b.contacts.pbz[s];
  return same;
}

// Every particle's fields by id and every contact's by key, bitwise (the storage order may differ).
bool same_state_by_id(const EngineState& a, const EngineState& b) {
  const Particles &p = a.particles, &q = b.particles;
  if (p.size() != q.size() || a.contacts.size() != b.contacts.size() || a.step != b.step || a.t != b.t || a.L != b.L) return false;
  std::vector<std::size_t> at_p(p.size()), at_q(q.size());
  for (std::size_t k = 0; k < p.size(); ++k) { at_p[static_cast<std::size_t>(p.id[k])] = k; at_q[static_cast<std::size_t>(q.id[k])] = k; }
  for (std::size_t i = 0; i < p.size(); ++i)
    for (const auto& f : kParticleFields)
      if ((p.*f.member)[at_p[i]] != (q.*f.member)[at_q[i]]) return false;
  ContactMap cb = b.contacts;
  cb.rehash();  // as read from a file: no hash index yet
  for (std::size_t s = 0; s < a.contacts.size(); ++s) {
    const std::int64_t t = cb.find(a.contacts.key[s]);
    if (t < 0) return false;
    for (const auto& f : kContactFields)
      if ((a.contacts.*f.member)[s] != (cb.*f.member)[static_cast<std::size_t>(t)]) return false;
  }
  return true;
}

// The largest difference between two time series with the same rows, relative to each
// column's largest magnitude.
double largest_relative_difference(const std::string& csv_a, const std::string& csv_b) {
  const auto table = [](const std::string& text) {
    std::vector<std::vector<double>> rows;
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::vector<double> row;
      std::istringstream cells(line);
      for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
      rows.push_back(row);
    }
    return rows;
  };
  const auto a = table(csv_a), b = table(csv_b);
  if (a.size() != b.size() || a.empty()) return 1e300;
  double worst = 0;
  for (std::size_t c = 0; c < a[0].size(); ++c) {
    double scale = 0;
    for (const auto& r : a) scale = std::max(scale, std::fabs(r[c]));
    for (std::size_t r = 0; r < a.size(); ++r)
      if (scale > 0) worst = std::max(worst, std::fabs(a[r][c] - b[r][c]) / scale);
  }
  return worst;
}

}  // namespace

TEST_CASE("2M steps straight == M steps, stop, resume for M more: identical rows and bit-identical state") {
  const auto dir = test_dir("resume_identity");
  const std::string agg = make_aggregate(dir, 256, 4);
  RunConfig straight = small_run(agg, dir + "/straight");
  straight.max_steps = 6000;
  const RunOutcome a = start_run(straight, false);
  CHECK(a.step_limit);
  CHECK(a.steps == 6000);
  RunConfig split = small_run(agg, dir + "/split");
  split.max_steps = 3100;  // not a block boundary: the averager's partial sums must be restored
  CHECK(start_run(split, false).steps == 3100);
  ResumeOptions more;
  more.max_steps = 6000;
  const RunOutcome b = resume_run(dir + "/split", more);
  CHECK(b.steps == 6000);
  const std::string rows_a = slurp(dir + "/straight/timeseries.csv"), rows_b = slurp(dir + "/split/timeseries.csv");
  CHECK(std::count(rows_a.begin(), rows_a.end(), '\n') == 31);  // header + 30 blocks
  CHECK(rows_a == rows_b);
  const std::string kin_a = slurp(dir + "/straight/kinetic_pressure.csv"), kin_b = slurp(dir + "/split/kinetic_pressure.csv");
  CHECK(std::count(kin_a.begin(), kin_a.end(), '\n') == 31);
  CHECK(kin_a == kin_b);
  const auto ca = read_checkpoint(dir + "/straight/checkpoints/ckpt_6000.h5");
  const auto cb = read_checkpoint(dir + "/split/checkpoints/ckpt_6000.h5");
  CHECK(same_state(ca.engine, cb.engine));
  // Only the last two checkpoints are kept.
  int n_ckpt = 0;
  for (const auto& e : fs::directory_iterator(dir + "/split/checkpoints")) n_ckpt += e.path().extension() == ".h5";
  CHECK(n_ckpt == 2);
  // The run directory is refused without --force.
  CHECK_THROWS_WITH_AS(start_run(split, false), doctest::Contains("already holds results"), std::runtime_error);
  // config.json is complete and parses back.
  const RunConfig back = RunConfig::from_json(slurp(dir + "/split/config.json"), "config.json");
  CHECK(back.cv == split.cv);
  CHECK(back.initial_bonds == "touching");
  CHECK(back.snapshot_phi == split.snapshot_phi);
  CHECK(back.n == 256);
}

// The run loop keeps the contact records only in the steps an output follows (the engine's
// on-request mode). A stop by signal is the one it cannot foresee: it takes one step more, so
// the checkpoint it writes holds that step's records, bit for bit those of a run that ends there.
TEST_CASE("a run stopped by a signal: its checkpoint is the step it stopped at, with that step's contact records") {
  const auto dir = test_dir("signal_records");
  const std::string agg = make_aggregate(dir, 256, 5);
  RunConfig stopped = small_run(agg, dir + "/stopped");
  stopped.max_steps = 2000000;  // the signal ends it long before
  // Raised once the loop has written its first row (its handlers are in place by then); not at
  // all if the run has ended without one (the handlers are gone then: it would kill the test).
  const std::string series = dir + "/stopped/timeseries.csv";
  std::jthread signaller([&series](std::stop_token ended) {
    for (int k = 0; k < 6000 && !ended.stop_requested(); ++k) {
      std::ifstream in(series);
      std::string header, row;
      if (std::getline(in, header) && std::getline(in, row)) {
        std::raise(SIGUSR1);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  const auto a = [&] {
    try {
      const RunOutcome r = start_run(stopped, false);
      signaller.request_stop();
      return r;
    } catch (...) {
      signaller.request_stop();
      throw;
    }
  }();
  REQUIRE(a.interrupted);
  REQUIRE(a.steps > 0);
  const std::string log = slurp(dir + "/stopped/run.log");
  CHECK(log.find("stopped by signal " + std::to_string(SIGUSR1) + " at step " + std::to_string(a.steps) + " ") != std::string::npos);
  RunConfig ends = small_run(agg, dir + "/ends");
  ends.max_steps = a.steps;
  CHECK(start_run(ends, false).steps == a.steps);
  const auto ca = read_checkpoint(dir + "/stopped/checkpoints/ckpt_" + std::to_string(a.steps) + ".h5");
  const auto cb = read_checkpoint(dir + "/ends/checkpoints/ckpt_" + std::to_string(a.steps) + ".h5");
  CHECK(same_state_by_id(ca.engine, cb.engine));
  REQUIRE(ca.engine.contacts.size() == cb.engine.contacts.size());
  for (const auto& f : kSlotOutputFields) CHECK((ca.engine.slot_outputs.*f.member) == (cb.engine.slot_outputs.*f.member));
}

TEST_CASE("resume with another Verlet skin continues bit for bit, by particle id (the skin is speed only)") {
  const auto dir = test_dir("resume_skin");
  const std::string agg = make_aggregate(dir, 256, 7);
  RunConfig straight = small_run(agg, dir + "/straight");
  straight.max_steps = 2400;
  start_run(straight, false);
  RunConfig split = small_run(agg, dir + "/split");
  split.max_steps = 1100;
  split.skin_r1 = 0.05;  // many more rebuilds than the default 0.6 ...
  start_run(split, false);
  const std::int64_t rebuilds_saved = read_checkpoint(dir + "/split/checkpoints/ckpt_1100.h5").engine.rebuilds;
  ResumeOptions more;
  more.skin_r1 = 1.5;  // ... then a wider one than the saved list was built for: it is rebuilt at the first step
  more.max_steps = 1101;
  resume_run(dir + "/split", more);
  CHECK(read_checkpoint(dir + "/split/checkpoints/ckpt_1101.h5").engine.rebuilds == rebuilds_saved + 1);
  more.max_steps = 2400;
  resume_run(dir + "/split", more);
  const auto a = read_checkpoint(dir + "/straight/checkpoints/ckpt_2400.h5"), b = read_checkpoint(dir + "/split/checkpoints/ckpt_2400.h5");
  CHECK(b.engine.rebuilds > a.engine.rebuilds);  // the new skin was used
  // Every particle and contact bitwise; the storage order (re-sorted at other rebuilds) differs,
  // and with it the order of the sums behind the time series: equal to round-off.
  CHECK(same_state_by_id(a.engine, b.engine));
  CHECK(largest_relative_difference(slurp(dir + "/straight/timeseries.csv"), slurp(dir + "/split/timeseries.csv")) < 1e-12);
  CHECK(RunConfig::from_json(b.config_json, "checkpoint").skin_r1 == 1.5);
  more.skin_r1 = 2.5;
  CHECK_THROWS_WITH_AS(resume_run(dir + "/split", more), doctest::Contains("--skin must lie in (0, 2)"), std::invalid_argument);
}

TEST_CASE("a truncated or flipped-byte checkpoint is detected and the previous one is used") {
  const auto dir = test_dir("corrupt_checkpoint");
  const std::string agg = make_aggregate(dir, 256, 5);
  RunConfig c = small_run(agg, dir + "/run");
  c.max_steps = 1000;
  start_run(c, false);
  ResumeOptions more;
  more.max_steps = 2000;
  resume_run(dir + "/run", more);  // checkpoints at 1000 and 2000
  const std::string newest = dir + "/run/checkpoints/ckpt_2000.h5";
  REQUIRE(fs::exists(newest));
  {  // flip one byte in the middle of the file
    std::fstream f(newest, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(newest) / 2));
    char byte = 0;
    f.read(&byte, 1);
    f.seekp(static_cast<std::streamoff>(fs::file_size(newest) / 2));
    byte = static_cast<char>(byte ^ 0x5a);
    f.write(&byte, 1);
  }
  CHECK_THROWS_AS(read_checkpoint(newest), std::runtime_error);
  more.max_steps = 2500;
  const RunOutcome r = resume_run(dir + "/run", more);  // falls back to ckpt_1000
  CHECK(r.steps == 2500);
  // Truncated newest checkpoint: same fallback.
  const std::string latest = dir + "/run/checkpoints/ckpt_2500.h5";
  REQUIRE(fs::exists(latest));
  fs::resize_file(latest, fs::file_size(latest) / 3);
  more.max_steps = 2600;
  CHECK(resume_run(dir + "/run", more).steps == 2600);
}

TEST_CASE("resume refuses a directory without checkpoints and a checkpoint of another schema") {
  const auto dir = test_dir("resume_refusals");
  fs::create_directories(dir + "/empty");
  CHECK_THROWS_WITH_AS(resume_run(dir + "/empty", {}), doctest::Contains("no checkpoints"), std::runtime_error);
  fs::create_directories(dir + "/other/checkpoints");
  {
    const auto h = h5::File::create(dir + "/other/checkpoints/ckpt_10.h5");
    h.set("format", std::string("dustdem-checkpoint"));
    h.set("schema_version", std::int64_t{99});
    h.set("program_version", std::string("0.0.9"));
  }
  CHECK_THROWS_AS(read_checkpoint(dir + "/other/checkpoints/ckpt_10.h5"), std::runtime_error);
  CHECK_THROWS_WITH(read_checkpoint(dir + "/other/checkpoints/ckpt_10.h5"), doctest::Contains("schema_version 99"));
  // Refused with the schema and the version that wrote it, and the checkpoint is left alone.
  CHECK_THROWS_WITH_AS(resume_run(dir + "/other", {}), doctest::Contains("written by dustdem 0.0.9"), CheckpointSchemaError);
  CHECK(fs::exists(dir + "/other/checkpoints/ckpt_10.h5"));
}

namespace {
// What a kill before the first checkpoint leaves of a run made by start_run: config.json,
// the CSVs (rows that the new start writes again), run.log's first two lines; checkpoints/
// and snapshots/ empty.
void strip_to_a_kill_before_the_first_checkpoint(const std::string& run) {
  for (const char* sub : {"/checkpoints", "/snapshots"}) {
    fs::remove_all(run + sub);
    fs::create_directories(run + sub);
  }
  fs::remove(run + "/run.xdmf");
  std::istringstream log(slurp(run + "/run.log"));
  std::string first, second;
  std::getline(log, first);
  std::getline(log, second);
  std::ofstream(run + "/run.log") << first << "\n" << second << "\n";
}
}  // namespace

TEST_CASE("a run stopped before its first checkpoint starts again from config.json on resume; one that got further is refused") {
  const auto dir = test_dir("resume_before_first_checkpoint");
  const std::string agg = make_aggregate(dir, 256, 6);
  const auto stint = [&](const std::string& name, std::int64_t steps, std::vector<double> snapshot_phi = {0.02}) {
    RunConfig c = small_run(agg, dir + "/" + name);
    c.max_steps = steps;
    c.snapshot_phi = std::move(snapshot_phi);
    start_run(c, false);
    return dir + "/" + name;
  };
  stint("straight", 700);
  strip_to_a_kill_before_the_first_checkpoint(stint("killed", 300));
  // killed while writing its first checkpoint: the temporary of a writer that is gone
  std::ofstream(dir + "/killed/checkpoints/.ckpt_300.h5.tmp.999999999") << "cut off";
  ResumeOptions more;
  more.max_steps = 700;
  more.program_version = "test-again";
  const RunOutcome r = resume_run(dir + "/killed", more);
  CHECK(r.steps == 700);
  CHECK(slurp(dir + "/killed/run.log").find("no checkpoint yet (the run stopped before its first one): it starts again from step 0") !=
        std::string::npos);
  CHECK(same_state(read_checkpoint(dir + "/straight/checkpoints/ckpt_700.h5").engine,
                   read_checkpoint(dir + "/killed/checkpoints/ckpt_700.h5").engine));
  CHECK(slurp(dir + "/straight/timeseries.csv") == slurp(dir + "/killed/timeseries.csv"));
  CHECK(RunConfig::from_json(slurp(dir + "/killed/config.json"), "config.json").program_version == "test-again");
  CHECK(!fs::exists(dir + "/killed/checkpoints/.ckpt_300.h5.tmp.999999999"));

  // Got further than its start: refused, and every file is left where it was.
  const auto refused = [&](const std::string& run, const std::string& why) {
    const std::string series = slurp(run + "/timeseries.csv");
    CHECK_THROWS_WITH_AS(resume_run(run, more), doctest::Contains(why.c_str()), std::runtime_error);
    CHECK(slurp(run + "/timeseries.csv") == series);
    CHECK(fs::exists(run + "/config.json"));
  };
  // (a) every checkpoint set aside as corrupt by an earlier resume
  stint("corrupt", 300);
  fs::rename(dir + "/corrupt/checkpoints/ckpt_300.h5", dir + "/corrupt/checkpoints/ckpt_300.h5.corrupt");
  refused(dir + "/corrupt", "ckpt_300.h5.corrupt is there");
  CHECK(fs::exists(dir + "/corrupt/checkpoints/ckpt_300.h5.corrupt"));
  // (b) checkpoints deleted (to save space) after a stint that ended at its step limit
  stint("pruned", 300, {});
  fs::remove_all(dir + "/pruned/checkpoints");
  refused(dir + "/pruned", "says \"stopped at the step limit\"");
  // (c) a snapshot there (a run writes one only with a checkpoint), the log as after a kill
  strip_to_a_kill_before_the_first_checkpoint(stint("snapped", 300));
  std::ofstream(dir + "/snapped/snapshots/phi_0.0100.h5") << "a snapshot";
  refused(dir + "/snapped", "phi_0.0100.h5 is there");
  // (d) config.json names an aggregate that is not the run's (regenerated with another seed)
  strip_to_a_kill_before_the_first_checkpoint(stint("other", 300));
  {
    RunConfig said = RunConfig::from_json(slurp(dir + "/other/config.json"), "config.json");
    said.seed += 1;
    std::ofstream(dir + "/other/config.json") << said.to_json();
  }
  const std::string series = slurp(dir + "/other/timeseries.csv");
  CHECK_THROWS_WITH_AS(resume_run(dir + "/other", more), doctest::Contains("not its aggregate"), std::invalid_argument);
  CHECK(slurp(dir + "/other/timeseries.csv") == series);
  // (e) neither checkpoints nor config.json
  fs::create_directories(dir + "/bare");
  CHECK_THROWS_WITH_AS(resume_run(dir + "/bare", {}), doctest::Contains("no config.json"), std::runtime_error);
}

TEST_CASE("snapshots hold the box, particles and every contact; XDMF beside them") {
  const auto dir = test_dir("snapshots");
  const std::string agg = make_aggregate(dir, 256, 6);
  RunConfig c = small_run(agg, dir + "/run");
  c.phi_stop = 0.03;
  const RunOutcome r = start_run(c, false);
  CHECK(r.finished);
  const std::string snap = dir + "/run/snapshots/phi_0.020.h5";
  REQUIRE(fs::exists(snap));
  CHECK(fs::exists(dir + "/run/snapshots/phi_0.020.xdmf"));
  const SnapshotData s = read_snapshot(snap);
  CHECK(s.n == 256);
  CHECK(s.phi >= 0.02);
  CHECK(s.phi < 0.0201);
  CHECK(s.x.size() >= 255);
  for (std::size_t k = 0; k < s.x.size(); ++k) {
    CHECK(s.x[k] >= -0.8255);
    CHECK(s.F_jkr[k] == doctest::Approx(s.Fc * jkr::z_closed_form(s.x[k])).epsilon(1e-8));
  }
  CHECK(slurp(dir + "/run/snapshots/phi_0.020.xdmf").find("phi_0.020.h5:/particles/position") != std::string::npos);
  CHECK(fs::exists(dir + "/run/run.log"));
  CHECK(slurp(dir + "/run/run.log").find("reached phi_stop") != std::string::npos);
  // Analysis reads the files only.
  const auto rep = analysis::analyze_run(dir + "/run");
  CHECK(rep.snapshots == 1);
  CHECK(rep.series_rows > 10);
  for (const char* f : {"series.csv", "dissipation.csv", "snapshot_stats.csv", "fcum_all_phi_0.020.csv", "fcum_pos_phi_0.020.csv",
                        "pdiff_all_d0.01_phi_0.020.csv", "pdiff_pos_d0.001_phi_0.020.csv"})
    CHECK(fs::exists(dir + "/run/analysis/" + f));
  // The fabric and shape of the snapshot end its row of snapshot_stats.csv (issue 15).
  {
    std::istringstream stats(slurp(dir + "/run/analysis/snapshot_stats.csv"));
    std::string header, row;
    std::getline(stats, header);
    std::getline(stats, row);
    const std::string cols = analysis::structure_csv_columns();
    REQUIRE(header.size() > cols.size());
    CHECK(header.substr(header.size() - cols.size()) == cols);
    const auto expect = analysis::structure_csv_row(analysis::structure_measures(s.position, s.id, s.contact_ids, s.F_jkr, s.L), s.r1);
    std::vector<double> fields;
    for (std::size_t a = 0; a <= row.size();) {
      const std::size_t comma = std::min(row.find(',', a), row.size());
      fields.push_back(std::stod(row.substr(a, comma - a)));
      a = comma + 1;
    }
    REQUIRE(fields.size() >= expect.size());
    for (std::size_t k = 0; k < expect.size(); ++k)
      CHECK(fields[fields.size() - expect.size() + k] == doctest::Approx(expect[k]).epsilon(1e-9));
    CHECK(expect[0] + expect[1] + expect[2] == doctest::Approx(1.0));  // tr <n n> = 1
  }
  CHECK_THROWS_WITH_AS(analysis::analyze_run(dir), doctest::Contains("no config.json"), std::runtime_error);

  // The time series of a run still writing it may end inside a row: that row alone is left out.
  const std::string series = slurp(dir + "/run/timeseries.csv");
  const std::size_t last_row = series.rfind('\n', series.size() - 2) + 1;
  auto write_series = [&](const std::string& text) { std::ofstream(dir + "/run/timeseries.csv", std::ios::binary) << text; };
  write_series(series.substr(0, last_row + 7));
  const auto cut = analysis::analyze_run(dir + "/run");
  CHECK(cut.unfinished_last_row);
  CHECK(cut.series_rows == rep.series_rows - 1);
  CHECK_FALSE(rep.unfinished_last_row);
  // Anything else malformed is one error naming the file, line, column and value.
  const std::size_t row3 = [&] { std::size_t p = 0; for (int k = 0; k < 3; ++k) p = series.find('\n', p) + 1; return p; }();
  write_series(series.substr(0, row3) + "0.5x" + series.substr(series.find(',', row3)));
  CHECK_THROWS_WITH_AS(analysis::analyze_run(dir + "/run"), doctest::Contains("timeseries.csv: line 4, column 't_tc': '0.5x' is not a number"),
                       std::runtime_error);
  write_series(series.substr(0, row3) + "1,2,3\n" + series.substr(row3));
  CHECK_THROWS_WITH_AS(analysis::analyze_run(dir + "/run"), doctest::Contains("timeseries.csv: line 4 has 3 fields, the header has 25"),
                       std::runtime_error);
  write_series(series);
  // A corrupt snapshot stops the analysis with its name and leaves the previous analysis/ whole.
  // (The time series loses a row first, so a half-done analysis would show in series.csv.)
  analysis::analyze_run(dir + "/run");
  const std::string before = slurp(dir + "/run/analysis/series.csv");
  write_series(series.substr(0, last_row));
  fs::resize_file(snap, fs::file_size(snap) / 2);
  CHECK_THROWS_WITH_AS(analysis::analyze_run(dir + "/run"), doctest::Contains("phi_0.020.h5"), std::exception);
  CHECK(slurp(dir + "/run/analysis/series.csv") == before);
  CHECK(fs::exists(dir + "/run/analysis/fcum_all_phi_0.020.csv"));
  CHECK_FALSE(fs::exists(dir + "/run/analysis.partial"));
}

TEST_CASE("a fatal error out of the step loop and a checkpoint fallback reach run.log") {
  const auto dir = test_dir("fatal_in_run_log");
  const std::string agg = make_aggregate(dir, 256, 7);
  RunConfig c = small_run(agg, dir + "/run");
  c.max_steps = 200;
  start_run(c, false);
  ResumeOptions more;
  more.max_steps = 400;
  resume_run(dir + "/run", more);  // checkpoints at 200 and 400
  // A particle thrown at 1e6 m/s: the first step blows up. Written as a valid checkpoint.
  CheckpointData d = read_checkpoint(dir + "/run/checkpoints/ckpt_400.h5");
  d.engine.particles.vx[0] = 1e6;
  fs::remove(dir + "/run/checkpoints/ckpt_400.h5");
  write_checkpoint(dir + "/run/checkpoints/ckpt_400.h5", d);
  // And a corrupt newer one, so that resume falls back (with a warning) to it.
  std::ofstream(dir + "/run/checkpoints/ckpt_500.h5") << "not a checkpoint";
  more.max_steps = 600;
  CHECK_THROWS_WITH_AS(resume_run(dir + "/run", more), doctest::Contains("blow-up at step 401"), std::runtime_error);
  const std::string log = slurp(dir + "/run/run.log");
  CHECK(log.find("skipping unusable checkpoint") != std::string::npos);
  CHECK(log.find("ckpt_500.h5.corrupt") != std::string::npos);
  CHECK(log.find("[error] blow-up at step 401") != std::string::npos);
}

TEST_CASE("an aggregate the engine refuses (overlap, bond not touching) is named in the message") {
  const auto dir = test_dir("refused_aggregate");
  AggregateFile f;
  f.aggregate = generate_aggregate(AggregateType::Bcca, 64, 5, 1e-7);
  f.aggregate.positions[0].x += 1e-7;  // half a radius: particle 0 now overlaps a neighbour
  f.material = Material::preset("ice");
  f.report = structure_report(f.aggregate);
  f.program_version = "test";
  write_aggregate_file(dir + "/moved.h5", f, true);
  CHECK_THROWS_WITH_AS(start_run(small_run(dir + "/moved.h5", dir + "/run"), false),
                       doctest::Contains((dir + "/moved.h5: particles 0 and").c_str()), std::invalid_argument);
}
