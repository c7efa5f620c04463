// Hardened readers (issue 14): damaged aggregate files, snapshots and checkpoints are one clear
// line naming the file, dataset and value; histograms are bounded; a checkpoint held open by
// another program is refused, not set aside as corrupt; stale temporaries are cleaned up.
#include <doctest/doctest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "aggregate/aggregate.hpp"
#include "aggregate/structure.hpp"
#include "analysis/analyze_run.hpp"
#include "analysis/force_statistics.hpp"
#include "h5_surgery.hpp"
#include "io/aggregate_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/h5.hpp"
#include "io/run_directory.hpp"
#include "io/snapshot_file.hpp"
#include "io/timeseries_csv.hpp"
#include "run/production_run.hpp"
#include "test_paths.hpp"

using namespace dustdem;
namespace fs = std::filesystem;

namespace {

AggregateFile tiny_aggregate(std::int64_t n = 256) {
  AggregateFile f;
  f.aggregate = generate_aggregate(AggregateType::Bcca, n, 5, 1e-7);
  f.material = Material::preset("ice");
  f.report = structure_report(f.aggregate);
  f.program_version = "test";
  return f;
}

// One tiny finished run (256 monomers, a snapshot at φ = 0.02, two checkpoints), made once.
const std::string& tiny_run() {
  static const std::string run = [] {
    const auto dir = test_dir("readers_run");
    write_aggregate_file(dir + "/agg.h5", tiny_aggregate(), true);
    RunConfig c;
    c.aggregate = dir + "/agg.h5";
    c.run_dir = dir + "/run";
    c.material = Material::preset("ice");
    c.cv = 1e-4;
    c.kn = 0.1;
    c.average_window_tc = 20;
    c.phi_stop = 0.03;
    c.progress_seconds = 1e9;
    c.checkpoint_minutes = 1e9;
    c.snapshot_phi = {0.02};
    c.program_version = "test";
    start_run(c, false);
    return c.run_dir;
  }();
  return run;
}

// A copy of the tiny run to damage.
std::string run_copy(const std::string& name) {
  const auto dir = test_dir(name);
  fs::copy(tiny_run(), dir + "/run", fs::copy_options::recursive);
  fs::remove_all(dir + "/run/analysis");
  return dir + "/run";
}

std::string snapshot_in(const std::string& run) { return run + "/snapshots/phi_0.020.h5"; }

// analyze on a damaged run: one error naming the file and what is wrong, no analysis.partial/.
void expect_analyze_refuses(const std::string& run, const std::string& needle) {
  CHECK_THROWS_WITH_AS(analysis::analyze_run(run), doctest::Contains(needle.c_str()), std::runtime_error);
  CHECK_FALSE(fs::exists(run + "/analysis.partial"));
}

}  // namespace

// ---- 2b. byte-identical files -----------------------------------------------------------------

TEST_CASE("the same contents written a second apart give the same bytes (no HDF5 time stamps)") {
  // tools/ensemble.sh --keep compares an aggregate in its output folder byte for byte with the
  // kept one, and a file's checksum should say whether two runs wrote the same; HDF5's default
  // object time stamps would break both.
  const auto dir = test_dir("readers_same_bytes");
  write_aggregate_file(dir + "/a.h5", tiny_aggregate(64), true);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  write_aggregate_file(dir + "/b.h5", tiny_aggregate(64), true);
  const auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const std::string a = bytes(dir + "/a.h5"), b = bytes(dir + "/b.h5");
  REQUIRE(a.size() > 0);
  CHECK(a == b);
}

// ---- 3. snapshots ----------------------------------------------------------------------------

TEST_CASE("snapshot schema 2: checksummed, round trip reads every dataset") {
  const std::string snap = snapshot_in(tiny_run());
  const SnapshotData s = read_snapshot(snap);
  CHECK(s.n == 256);
  CHECK(s.xi.size() == 3 * s.x.size());
  CHECK(s.phi_twist.size() == s.x.size());
  const auto f = h5::File::open_read(snap);
  CHECK(f.get_int("schema_version") == 2);
  CHECK(f.has_attribute("checksum"));
  CHECK(f.has_attribute("checksum", "contacts/F_jkr"));
}

TEST_CASE("snapshot: a flipped bit in a force, in contacts/ids, or in an attribute is named") {
  const std::string run = run_copy("snap_flip");
  const std::string snap = snapshot_in(run);
  const std::string pristine = run + "/pristine.h5";
  fs::copy_file(snap, pristine);
  // The low mantissa bit of one force: a finite, plausible, wrong value. The seal sees it
  // before HDF5 parses the file; behind a valid seal (resealed), the dataset's checksum.
  surgery::xor_byte(snap, surgery::data_offset(snap, "contacts/F_jkr") + 8 * 7, 0x01);
  CHECK_THROWS_WITH_AS(read_snapshot(snap), doctest::Contains("phi_0.020.h5: file checksum mismatch"), std::runtime_error);
  expect_analyze_refuses(run, "phi_0.020.h5: file checksum mismatch");
  surgery::reseal(snap);
  CHECK_THROWS_WITH_AS(read_snapshot(snap), doctest::Contains("dataset 'contacts/F_jkr': checksum mismatch"), std::runtime_error);
  expect_analyze_refuses(run, "phi_0.020.h5");
  // Any byte of the file, metadata included, and a cut file.
  for (const std::uint64_t at : {std::uint64_t{600}, std::uint64_t{fs::file_size(pristine) / 2}, std::uint64_t{fs::file_size(pristine) - 1}}) {
    fs::copy_file(pristine, snap, fs::copy_options::overwrite_existing);
    surgery::xor_byte(snap, at, 0x10);
    CHECK_THROWS_WITH_AS(read_snapshot(snap), doctest::Contains("file checksum mismatch"), std::runtime_error);
  }
  // A damaged seal itself (its magic, its length, its sum) is refused, not taken for an unsealed file.
  for (const std::uint64_t at : {std::uint64_t{3}, std::uint64_t{17}, std::uint64_t{25}}) {
    fs::copy_file(pristine, snap, fs::copy_options::overwrite_existing);
    surgery::xor_byte(snap, at, 0x01);
    CHECK_THROWS_AS(read_snapshot(snap), std::runtime_error);
  }
  fs::copy_file(pristine, snap, fs::copy_options::overwrite_existing);
  fs::resize_file(snap, fs::file_size(pristine) - 100);
  CHECK_THROWS_WITH_AS(read_snapshot(snap), doctest::Contains(fmt::format("were written (cut or extended", fs::file_size(pristine)).c_str()),
                       std::runtime_error);
  // One byte of contacts/ids (today: SIGSEGV in analyze).
  fs::copy_file(pristine, snap, fs::copy_options::overwrite_existing);
  surgery::xor_byte(snap, surgery::data_offset(snap, "contacts/ids") + 8 * 11 + 6, 0x40);
  surgery::reseal(snap);
  expect_analyze_refuses(run, "contacts/ids");
  // A low bit of a contact id: still in range, so only the checksum names it.
  fs::copy_file(pristine, snap, fs::copy_options::overwrite_existing);
  surgery::xor_byte(snap, surgery::data_offset(snap, "contacts/ids") + 8 * 11, 0x01);
  surgery::reseal(snap);
  expect_analyze_refuses(run, "dataset 'contacts/ids': checksum mismatch");
  // The box length (an attribute: the root checksum).
  fs::copy_file(pristine, snap, fs::copy_options::overwrite_existing);
  {
    const hid_t f = surgery::open_rw(snap);
    const hid_t a = H5Aopen(f, "L", H5P_DEFAULT);
    double L = 0;
    H5Aread(a, H5T_NATIVE_DOUBLE, &L);
    L *= 1.0000001;
    H5Awrite(a, H5T_NATIVE_DOUBLE, &L);
    H5Aclose(a);
    H5Fclose(f);
  }
  surgery::reseal(snap);
  expect_analyze_refuses(run, "checksum mismatch over the attributes");
}

TEST_CASE("snapshot: wrong shapes, ids out of range, self-contacts, NaN: file, dataset, row and value") {
  const std::string run = run_copy("snap_shapes");
  const std::string snap = snapshot_in(run);
  const SnapshotData good = read_snapshot(snap);
  auto damaged = [&](auto&& change, const std::string& needle) {
    SnapshotData s = good;
    change(s);
    write_snapshot(snap, s);  // a valid checksum over invalid content: the shape checks must catch it
    CAPTURE(needle);
    CHECK_THROWS_WITH_AS(read_snapshot(snap), doctest::Contains(needle.c_str()), std::runtime_error);
    expect_analyze_refuses(run, needle);
  };
  damaged([](SnapshotData& s) { s.F_jkr.resize(s.F_jkr.size() - 3); }, "dataset 'contacts/F_jkr' has");
  damaged([](SnapshotData& s) { s.F_damp.pop_back(); }, "dataset 'contacts/F_damp' has");
  damaged([](SnapshotData& s) { s.d.pop_back(); }, "dataset 'contacts/d' has");
  damaged([](SnapshotData& s) { s.xi.resize(s.xi.size() - 3); }, "dataset 'contacts/xi' has");
  damaged([](SnapshotData& s) { s.velocity.resize(s.velocity.size() - 3); }, "dataset 'particles/velocity' has");
  damaged([](SnapshotData& s) { s.id.pop_back(); }, "dataset 'particles/id' has");
  damaged([](SnapshotData& s) { s.contact_ids[4] = -1; }, "'contacts/ids' row 2 = (-1,");
  damaged([](SnapshotData& s) { s.contact_ids[5] = 256; }, "names no particle");
  damaged([](SnapshotData& s) { s.contact_ids[5] = s.contact_ids[4]; }, "in contact with itself");
  damaged([](SnapshotData& s) { s.id[3] = s.id[4]; }, "'particles/id' row 4: id");
  damaged([](SnapshotData& s) { s.F_jkr[9] = std::numeric_limits<double>::quiet_NaN(); }, "'contacts/F_jkr' row 9: nan is not finite");
  damaged([](SnapshotData& s) { s.position[7] = std::numeric_limits<double>::infinity(); }, "'particles/position' row 2: inf");
  damaged([](SnapshotData& s) { s.Fc = 0; }, "attribute 'Fc' = 0 is not a positive number");
  damaged([](SnapshotData& s) { s.L = std::numeric_limits<double>::quiet_NaN(); }, "attribute 'L' = nan");
}

TEST_CASE("snapshot schema 1 (no checksum) is still read, shapes checked") {
  const std::string run = run_copy("snap_v1");
  const std::string snap = snapshot_in(run);
  surgery::set_int_attribute(snap, "schema_version", 1);
  surgery::delete_attribute(snap, "checksum");
  CHECK(read_snapshot(snap).n == 256);
  CHECK(analysis::analyze_run(run).snapshots == 1);
  surgery::set_int_attribute(snap, "schema_version", 7);
  CHECK_THROWS_WITH_AS(read_snapshot(snap), doctest::Contains("schema_version 7 is not supported"), std::runtime_error);
}

TEST_CASE("the dustdem binary: a damaged snapshot is rc 1 with one line, no signal, no analysis.partial/") {
  const std::string run = run_copy("snap_cli");
  const std::string snap = snapshot_in(run);
  surgery::xor_byte(snap, surgery::data_offset(snap, "contacts/ids") + 8 * 11 + 6, 0x40);
  surgery::reseal(snap);  // behind a valid seal: the id range check must catch it (today: SIGSEGV)
  const std::string err = run + "/../err.txt";
  const int rc = std::system((dustdem_binary() + " analyze " + run + " > " + err + " 2>&1").c_str());
  REQUIRE(WIFEXITED(rc));
  CHECK(WEXITSTATUS(rc) == 1);
  const std::string text = slurp(err);
  CHECK(text.find("phi_0.020.h5") != std::string::npos);
  CHECK(std::count(text.begin(), text.end(), '\n') == 1);
  CHECK_FALSE(fs::exists(run + "/analysis.partial"));
}

// ---- 1. aggregate files ----------------------------------------------------------------------

TEST_CASE("aggregate file: a repeated or reversed bond row is refused naming both rows") {
  const auto dir = test_dir("agg_bonds");
  AggregateFile f = tiny_aggregate();
  const Bond b = f.aggregate.bonds[7];
  f.aggregate.bonds.push_back(b);
  write_aggregate_file(dir + "/dup.h5", f, true);
  CHECK_THROWS_WITH_AS(read_aggregate_file(dir + "/dup.h5"),
                       doctest::Contains(fmt::format("rows 7 = ({}, {}) and 255 = ({}, {}) join the same two particles", b.i, b.j, b.i, b.j).c_str()),
                       std::runtime_error);
  f.aggregate.bonds.back() = Bond{b.j, b.i};
  write_aggregate_file(dir + "/rev.h5", f, true);
  CHECK_THROWS_WITH_AS(read_aggregate_file(dir + "/rev.h5"), doctest::Contains("(reversed)"), std::runtime_error);
}

TEST_CASE("aggregate file: integers stored as floats, and reals as integers, are refused naming the dataset and type") {
  const auto dir = test_dir("agg_types");
  const AggregateFile f = tiny_aggregate();
  const std::string path = dir + "/a.h5";
  write_aggregate_file(path, f, true);
  std::vector<double> bonds;
  for (const auto& b : f.aggregate.bonds) bonds.insert(bonds.end(), {double(b.i), double(b.j)});
  surgery::replace_dataset(path, "bonds", H5T_NATIVE_DOUBLE, bonds.data(), f.aggregate.bonds.size(), 2);
  CHECK_THROWS_WITH_AS(read_aggregate_file(path), doctest::Contains("dataset 'bonds' is stored as 64-bit float, expected an integer type"),
                       std::runtime_error);
  write_aggregate_file(path, f, true);
  std::vector<std::int32_t> ints(3 * 256, 0);
  surgery::replace_dataset(path, "positions", H5T_NATIVE_INT32, ints.data(), 256, 3);
  CHECK_THROWS_WITH_AS(read_aggregate_file(path), doctest::Contains("dataset 'positions' is stored as 32-bit integer, expected a float type"),
                       std::runtime_error);
}

TEST_CASE("aggregate file: a dataset declared far larger than the file is one line, before any allocation") {
  const auto dir = test_dir("agg_huge");
  const std::string path = dir + "/a.h5";
  write_aggregate_file(path, tiny_aggregate(16), true);
  const hsize_t huge = 10'000'000'000'000ull;  // 1e13 rows x 3 doubles = 240 TB
  surgery::replace_dataset(path, "positions", H5T_NATIVE_DOUBLE, nullptr, huge, 3);
  CHECK(fs::file_size(path) < 100'000);
  CHECK_THROWS_WITH_AS(read_aggregate_file(path), doctest::Contains("'positions' has 10000000000000 rows but attribute n = 16"),
                       std::runtime_error);
  // With n to match, the size guard in h5.cpp (every reader's path) stops it.
  surgery::set_int_attribute(path, "n", static_cast<std::int64_t>(huge));
  CHECK_THROWS_WITH_AS(read_aggregate_file(path), doctest::Contains("dataset 'positions' declares 10000000000000 x 3 values"),
                       std::runtime_error);
  CHECK_THROWS_WITH_AS(h5::File::open_read(path).read_doubles("positions", 3), doctest::Contains("but the file has only"),
                       std::runtime_error);
}

// ---- 4. bounded histograms -------------------------------------------------------------------

TEST_CASE("force histogram: one force of 1e5 F_c or a NaN is a clear error, not gigabytes") {
  CHECK_THROWS_WITH_AS(analysis::differential_distribution({0.1, -0.5, 1e5}, 0.001), doctest::Contains("need 1e+08 bins"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(analysis::differential_distribution({0.1, std::nan("")}, 0.01), doctest::Contains("force 1 = nan is not finite"),
                       std::invalid_argument);
  CHECK_THROWS_AS(analysis::differential_distribution({0.1, std::numeric_limits<double>::infinity()}, 0.01), std::invalid_argument);
  // ±500 F_c at Δ = 0.001 still fits.
  CHECK(analysis::differential_distribution({-1.0, 500.0}, 0.001).size() == 501'001);
}

TEST_CASE("analyze: a snapshot with one force of 1e5 F_c stops with the file named") {
  const std::string run = run_copy("snap_big_force");
  const std::string snap = snapshot_in(run);
  SnapshotData s = read_snapshot(snap);
  s.F_jkr[3] = 1e5 * s.Fc;
  write_snapshot(snap, s);
  expect_analyze_refuses(run, "phi_0.020.h5: force histogram");
}

// ---- 2. checkpoints: busy is not corrupt -----------------------------------------------------

TEST_CASE("resume: a checkpoint held open for writing by another program is refused and left as it is") {
  const std::string run = run_copy("ckpt_busy");
  const auto ckpts = RunDirectory(run).checkpoints_newest_first();
  REQUIRE(ckpts.size() == 2);
  const std::string newest = ckpts.front();
  const std::string pid_file = run + "/../holder.pid";
  // h5py opens it 'r+' (HDF5 takes an exclusive flock) and sleeps.
  const std::string cmd = "/usr/bin/python3 -c \"import h5py, time, os; f = h5py.File('" + newest +
                          "', 'r+'); open('" + pid_file + ".tmp', 'w').write(str(os.getpid())); os.rename('" + pid_file +
                          ".tmp', '" + pid_file + "'); time.sleep(60)\" > /dev/null 2>&1 &";
  REQUIRE(std::system(cmd.c_str()) == 0);
  for (int k = 0; k < 200 && !fs::exists(pid_file); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  REQUIRE(fs::exists(pid_file));
  const pid_t holder = static_cast<pid_t>(std::stol(slurp(pid_file)));
  CHECK_THROWS_WITH_AS(resume_run(run, {}), doctest::Contains((newest + ": in use by another program").c_str()), FileUnavailable);
  CHECK(fs::exists(newest));
  CHECK_FALSE(fs::exists(newest + ".corrupt"));
  ::kill(holder, SIGTERM);
  // Once it is closed, the same checkpoint is used.
  for (int k = 0; k < 200; ++k) {
    const int fd = ::open(newest.c_str(), O_RDONLY);
    const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    ::close(fd);
    if (free) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  CHECK_NOTHROW(read_checkpoint(newest));
}

TEST_CASE("resume: a checkpoint that cannot be opened (no permission) is not renamed .corrupt") {
  if (::geteuid() == 0) return;  // root reads anything: nothing to test
  const std::string run = run_copy("ckpt_perm");
  const std::string newest = RunDirectory(run).checkpoints_newest_first().front();
  fs::permissions(newest, fs::perms::none);
  CHECK_THROWS_AS(resume_run(run, {}), FileUnavailable);
  CHECK(fs::exists(newest));
}

TEST_CASE("resume: temporaries of checkpoint writers that are gone are removed, a live one is kept") {
  const std::string run = run_copy("ckpt_stale");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // reaped: its pid names no process (kill gives ESRCH)
  const std::string stale = run + "/checkpoints/.ckpt_42.h5.tmp." + std::to_string(child);
  const std::string live = run + "/checkpoints/.ckpt_43.h5.tmp." + std::to_string(::getpid());
  std::ofstream(stale) << "half";
  std::ofstream(live) << "half";
  const auto removed = RunDirectory(run).remove_stale_temporaries();
  REQUIRE(removed.size() == 1);
  CHECK(removed[0] == stale);
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(live));
}

// ---- 5. write failures name the path and errno -----------------------------------------------

TEST_CASE("a write that fails names the path and the errno text; HDF5 holds no half-written file") {
  const auto dir = test_dir("write_fail");
  // /dev/full: every write gives ENOSPC.
  CHECK_THROWS_WITH_AS(write_file_bytes("/dev/full", std::vector<char>(10, 'x')), doctest::Contains("/dev/full: write failed: No space left on device"),
                       std::runtime_error);
  // The time series: every row is flushed, so a full disk shows at the row that failed.
  CHECK_THROWS_WITH_AS(TimeSeriesCsv::create("/dev/full", {"t_tc", "phi"}), doctest::Contains("/dev/full: write failed: No space left on device"),
                       std::runtime_error);
  {
    auto f = h5::File::create(dir + "/x.h5");
    f.write("data", std::vector<double>{1, 2, 3}, 1);
    fs::remove(dir + "/x.h5");
  }
  CHECK(fs::exists(dir + "/x.h5"));  // written by the destructor (never saved)
  CHECK(h5::File::open_read(dir + "/x.h5").read_doubles("data", 1).size() == 3);
}

TEST_CASE("the dustdem binary: std::bad_alloc is one line naming the subcommand") {
#if defined(__SANITIZE_ADDRESS__)
  MESSAGE("skipped under AddressSanitizer (it cannot run with a small ulimit -v)");
#else
  const auto dir = test_dir("bad_alloc");
  // 2^26 monomers in 400 MB of address space.
  const std::string cmd = "bash -c 'ulimit -v 400000; " + dustdem_binary() + " aggregate --n 67108864 --seed 1 -o " + dir +
                          "/big.h5' > " + dir + "/out.txt 2>&1";
  const int rc = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(rc));
  CHECK(WEXITSTATUS(rc) == 1);
  CHECK(slurp(dir + "/out.txt").find("dustdem aggregate: out of memory (std::bad_alloc)") != std::string::npos);
#endif
}
