// One process per run directory (issue 14, item 1): a second compress, resume or
// compress --force into a directory that a running dustdem holds is refused, naming the
// holder, and touches nothing; a stale lock is taken over with a warning; concurrent analyses
// take turns. Every test runs real dustdem processes.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_process.hpp"

namespace fs = std::filesystem;

namespace {

std::string make_aggregate(const std::string& dir) {
  const std::string path = dir + "/a.h5";
  REQUIRE(run_dustdem("aggregate --n 256 --seed 2 -o " + path).rc == 0);
  return path;
}

// A compression that goes on far longer than any test (C_v = 1e-6 to φ = 0.7), logging
// progress and checkpointing often, one thread (the test machines are small).
std::string long_compress(const std::string& agg, const std::string& run_dir) {
  return "compress " + agg + " -o " + sh_quoted(run_dir) +
         " --cv 1e-6 --phi-stop 0.7 --progress-seconds 0.2 --checkpoint-minutes 0.005 --threads 1";
}

bool has_checkpoint(const std::string& run_dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir + "/checkpoints", ec))
    if (e.path().extension() == ".h5" && e.path().filename().string().rfind("ckpt_", 0) == 0) return true;
  return false;
}

bool lock_names(const std::string& run_dir, pid_t pid) {
  return slurp(run_dir + "/.lock").find("pid=" + std::to_string(pid) + "\n") != std::string::npos;
}

}  // namespace

TEST_CASE("a second compress, compress --force or resume into a running run is refused naming the holder, touching nothing") {
  const auto dir = test_dir("lock_second_process");
  const std::string agg = make_aggregate(dir), run_dir = dir + "/run";
  Background first(long_compress(agg, run_dir), dir + "/first.out");
  // With a checkpoint there, resume meets the lock itself (without one it stops at the listing).
  REQUIRE(wait_until([&] { return lock_names(run_dir, first.pid()) && has_checkpoint(run_dir); }));
  const std::string config_before = slurp(run_dir + "/config.json");
  const std::string pid = std::to_string(first.pid());
  for (const std::string& second : {"compress " + agg + " -o " + run_dir, "compress " + agg + " -o " + run_dir + " --force",
                                    "compress " + agg + " -o " + run_dir + " --force --cv 1e-4", "resume " + run_dir,
                                    "resume " + run_dir + " --phi-stop 0.5"}) {
    CAPTURE(second);
    const auto r = run_dustdem(second);
    CHECK(r.rc != 0);
    CHECK(r.output.find(run_dir + " is in use by dustdem pid " + pid + " on host ") != std::string::npos);
    CHECK(r.output.find("kill -TERM " + pid) != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);  // one line
  }
  // The first run's files are as it keeps them: nothing removed, nothing rewritten.
  CHECK(slurp(run_dir + "/config.json") == config_before);
  for (const char* f : {"timeseries.csv", "kinetic_pressure.csv", "run.log", "checkpoints", "snapshots"}) CHECK(fs::exists(run_dir + "/" + f));
  CHECK(slurp(run_dir + "/run.log").find("in use") == std::string::npos);
  CHECK(first.stop() == 0);
  const std::string out = slurp(dir + "/first.out");
  CHECK(out.find("stopped by signal 15") != std::string::npos);
  CHECK(out.find("compressing") != std::string::npos);
  // Released: the file names nobody, and the run resumes.
  CHECK(slurp(run_dir + "/.lock").empty());
  CHECK(run_dustdem("resume " + run_dir + " --max-steps 1").rc == 0);
}

TEST_CASE("a stale lock (its holder is gone) is taken over with a warning naming the old pid") {
  const auto dir = test_dir("lock_stale");
  const std::string agg = make_aggregate(dir), run_dir = dir + "/run";
  fs::create_directories(run_dir);
  std::ofstream(run_dir + "/.lock") << "pid=999999\nhost=elsewhere\nsince=2020-01-01T00:00:00Z\n";
  const auto r = run_dustdem("compress " + agg + " -o " + run_dir + " --max-steps 10");
  CHECK(r.rc == 0);
  CHECK(r.output.find("stale lock of dustdem pid 999999 on host elsewhere") != std::string::npos);
  CHECK(slurp(run_dir + "/run.log").find("stopped at the step limit 10") != std::string::npos);
  CHECK(slurp(run_dir + "/.lock").empty());
  // A SIGKILLed run leaves its name in the file; the next resume takes over from it.
  Background killed("resume " + run_dir + " --max-steps 0", dir + "/killed.out");
  REQUIRE(wait_until([&] { return lock_names(run_dir, killed.pid()); }));
  kill(killed.pid(), SIGKILL);
  killed.wait();
  const auto again = run_dustdem("resume " + run_dir + " --max-steps 20");
  CHECK(again.rc == 0);
  CHECK(again.output.find("stale lock of dustdem pid " + std::to_string(killed.pid())) != std::string::npos);
}

TEST_CASE("three analyses of one run at once take turns and leave a whole analysis/") {
  const auto dir = test_dir("lock_analyze");
  const std::string agg = make_aggregate(dir), run_dir = dir + "/run";
  REQUIRE(run_dustdem("compress " + agg + " -o " + run_dir + " --cv 1e-4 --kn 0.1 --phi-stop 0.03 --snapshot-phi 0.015,0.02,0.025").rc == 0);
  const std::string one = dustdem_binary() + " analyze " + run_dir + " > /dev/null 2>&1 || echo FAILED";
  for (int round = 0; round < 4; ++round) {
    CAPTURE(round);
    const auto r = run_shell("(" + one + ") & (" + one + ") & (" + one + ") & wait");
    CHECK(r.output.find("FAILED") == std::string::npos);
    int files = 0;
    for (const auto& e : fs::directory_iterator(run_dir + "/analysis")) files += e.path().extension() == ".csv";
    CHECK(files == 3 + 3 * 6);  // series, dissipation, snapshot_stats + per snapshot 2 fcum and 4 pdiff
    CHECK_FALSE(fs::exists(run_dir + "/analysis.partial"));
    CHECK_FALSE(fs::exists(run_dir + "/analysis.old"));
  }
}
