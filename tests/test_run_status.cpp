// dustdem status (issue 15, item 3) on a running, a stopped (SIGTERM) and a finished run:
// running or not and by whom, φ and φ_stop, the step, speed, time left, the newest checkpoint,
// the tail of run.log, and the command that continues a stopped run.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>

#include "test_process.hpp"
#include "util/json_reader.hpp"

namespace fs = std::filesystem;

namespace {

mini_json::Value status_json(const std::string& run_dir) {
  const auto r = run_dustdem("--log-level warn status " + sh_quoted(run_dir) + " --json");
  REQUIRE(r.rc == 0);
  return mini_json::Parser(r.output).parse();
}

}  // namespace

TEST_CASE("status: running (with pid and host), stopped (with the quoted resume command), finished") {
  const auto dir = test_dir("status");
  REQUIRE(run_dustdem("aggregate --n 256 --seed 2 -o " + dir + "/a.h5").rc == 0);
  const std::string run_dir = dir + "/my run";  // a space: the resume command must quote it

  Background run("compress " + dir + "/a.h5 -o " + sh_quoted(run_dir) + " --cv 1e-6 --phi-stop 0.7 --progress-seconds 0.2 --threads 1",
                 dir + "/run.out");
  const auto progress_lines = [&] {
    const std::string log = slurp(run_dir + "/run.log");
    int n = 0;
    for (std::size_t at = log.find("] step "); at != std::string::npos; at = log.find("] step ", at + 1)) ++n;
    return n;
  };
  REQUIRE(wait_until([&] { return progress_lines() >= 3; }));
  // No checkpoint yet (the first comes after 30 minutes): a resume is still refused as in use.
  const auto resume = run_dustdem("resume " + sh_quoted(run_dir));
  CHECK(resume.rc != 0);
  CHECK(resume.output.find("is in use by dustdem pid " + std::to_string(run.pid())) != std::string::npos);
  {
    const auto s = status_json(run_dir);
    CHECK(s["state"].string == "running");
    CHECK(s["running"].boolean);
    CHECK(s["pid"].num() == run.pid());
    CHECK_FALSE(s["host"].string.empty());
    CHECK(s["phi"].num() > 0.012);
    CHECK(s["phi_stop"].num() == 0.7);
    CHECK(s["step"].num() > 0);
    CHECK(s["steps_per_second"].num() > 0);
    CHECK(s["seconds_left"].num() > 0);
    CHECK(s["checkpoint"].kind == mini_json::Value::Kind::Null);
    CHECK(s["log_tail"].size() == 5);
    CHECK(s["resume_command"].kind == mini_json::Value::Kind::Null);
    REQUIRE(s["history"]["stints"].size() == 1);
    CHECK(s["history"]["stints"][0]["ending"].string == "running");  // its process holds the lock
    const auto text = run_dustdem("status " + sh_quoted(run_dir));
    CHECK(text.rc == 0);
    CHECK(text.output.find(run_dir + ": running (dustdem pid " + std::to_string(run.pid())) != std::string::npos);
    CHECK(text.output.find("steps/s") != std::string::npos);
  }

  REQUIRE(run.stop() == 0);
  {
    const auto s = status_json(run_dir);
    CHECK(s["state"].string == "stopped");
    CHECK_FALSE(s["running"].boolean);
    CHECK(s["resume_command"].string == "dustdem resume '" + run_dir + "'");
    CHECK(s["checkpoint"].string.find("/checkpoints/ckpt_") != std::string::npos);
    CHECK(s["checkpoint_step"].num() == s["step"].num());
    CHECK(s["checkpoint_age_seconds"].num() >= 0);
    CHECK(s["log_tail"][4].string.find("stopped by signal 15") != std::string::npos);
    // Its history: one stint, named by the machine line the start wrote.
    const auto& h = s["history"];
    REQUIRE(h["stints"].size() == 1);
    CHECK(h["resumes"].num() == 0);
    CHECK(h["failed_starts"].num() == 0);
    CHECK(h["wall_seconds"].num() > 0);
    const auto& st = h["stints"][0];
    CHECK(st["kind"].string == "compress");
    CHECK(st["first_step"].num() == 0);
    CHECK(st["last_step"].num() == s["step"].num());
    CHECK(st["ending"].string == "signal 15");
    CHECK(st["workers"].string == "1 rank(s) x 1 thread(s)");
    CHECK(st["machine"].string.rfind("host ", 0) == 0);
    CHECK(st["machine"].string.find("; CPU ") != std::string::npos);
    CHECK_FALSE(st["version"].string.empty());
    CHECK(slurp(run_dir + "/run.log").find("] [info] machine: host ") != std::string::npos);
    const auto text = run_dustdem("status " + sh_quoted(run_dir));
    CHECK(text.output.find("continue with: dustdem resume '" + run_dir + "'") != std::string::npos);
    CHECK(text.output.find("history: 1 stint(s), 0 resume(s)") != std::string::npos);
  }

  const std::string done = dir + "/done";
  REQUIRE(run_dustdem("compress " + dir + "/a.h5 -o " + done + " --cv 1e-4 --kn 0.1 --phi-stop 0.013 --snapshot-phi ''").rc == 0);
  // Resumed to a little past where it stopped, on 2 threads: a second stint.
  const double phi_stopped = status_json(run_dir)["phi"].num();
  REQUIRE(run_dustdem("resume " + sh_quoted(run_dir) + " --phi-stop " + std::to_string(phi_stopped * 1.01) + " --threads 2").rc == 0);
  {
    const auto h = status_json(run_dir)["history"];
    REQUIRE(h["stints"].size() == 2);
    CHECK(h["resumes"].num() == 1);
    CHECK(h["stints"][1]["kind"].string == "resume");
    CHECK(h["stints"][1]["first_step"].num() == h["stints"][0]["last_step"].num());  // it stopped with a checkpoint
    CHECK(h["stints"][1]["ending"].string == "reached phi_stop");
    CHECK(h["stints"][1]["workers"].string == "1 rank(s) x 2 thread(s)");
  }
  {
    const auto s = status_json(done);
    CHECK(s["state"].string == "finished");
    CHECK(s["phi"].num() >= 0.013);
    CHECK(s["resume_command"].kind == mini_json::Value::Kind::Null);
  }
  const auto none = run_dustdem("status " + dir + "/nowhere");
  CHECK(none.rc != 0);
  CHECK(none.output.find("nowhere") != std::string::npos);
}

TEST_CASE("status history: a compress killed before its first checkpoint, started again by resume, then a failed resume") {
  const auto dir = test_dir("status_history");
  REQUIRE(run_dustdem("aggregate --n 256 --seed 2 -o " + dir + "/a.h5").rc == 0);
  const std::string run_dir = dir + "/run";
  {
    Background run("compress " + dir + "/a.h5 -o " + run_dir + " --cv 1e-6 --phi-stop 0.7 --progress-seconds 0.2 --threads 1",
                   dir + "/run.out");
    REQUIRE(wait_until([&] { return slurp(run_dir + "/run.log").find("] step ") != std::string::npos; }));
  }  // SIGKILL: no checkpoint, no closing line
  REQUIRE(run_dustdem("resume " + run_dir + " --max-steps 3000 --threads 2").rc == 0);  // starts again from step 0
  REQUIRE(run_dustdem("resume " + run_dir + " --max-steps 4000 --threads 1").rc == 0);
  // A resume that fails before it begins: every checkpoint cut short (set aside, none left).
  // Run in a zone 5 h 45 min east of UTC: its stamps must still be UTC (io/run_log.cpp).
  for (const auto& e : fs::directory_iterator(run_dir + "/checkpoints")) fs::resize_file(e.path(), 100);
  ::setenv("TZ", "XYZ-05:45", 1);
  const auto failed = run_dustdem("resume " + run_dir);
  ::unsetenv("TZ");
  CHECK(failed.rc != 0);
  CHECK(failed.output.find("no valid checkpoint") != std::string::npos);

  const auto h = status_json(run_dir)["history"];
  REQUIRE(h["stints"].size() == 3);
  CHECK(h["resumes"].num() == 2);
  CHECK(h["failed_starts"].num() == 1);
  const auto& killed = h["stints"][0];
  CHECK(killed["kind"].string == "compress");
  CHECK(killed["ending"].string == "cut off");
  CHECK(killed["last_step"].num() > 0);
  CHECK(killed["workers"].string == "1 rank(s) x 1 thread(s)");
  const auto& again = h["stints"][1];
  CHECK(again["kind"].string == "start again");
  CHECK(again["first_step"].num() == 0);
  CHECK(again["last_step"].num() == 3000);
  CHECK(again["ending"].string == "step limit");
  CHECK(again["workers"].string == "1 rank(s) x 2 thread(s)");
  const auto& resumed = h["stints"][2];
  CHECK(resumed["kind"].string == "resume");
  CHECK(resumed["first_step"].num() == 3000);
  CHECK(resumed["last_step"].num() == 4000);
  CHECK(resumed["ending"].string == "step limit");
  CHECK(resumed["workers"].string == "1 rank(s) x 1 thread(s)");
  const std::string log = slurp(run_dir + "/run.log");
  const std::size_t opening = log.rfind("] [info] resume " + run_dir + ": opening the newest valid checkpoint");
  REQUIRE(opening != std::string::npos);
  const std::size_t line = log.rfind('\n', opening) + 1;
  std::tm tm{};
  REQUIRE(std::sscanf(log.c_str() + line, "[%d-%d-%d %d:%d:%d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec) == 6);
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  CHECK(std::fabs(std::difftime(std::time(nullptr), ::timegm(&tm))) < 600);  // local stamps would be 20700 s off
}
