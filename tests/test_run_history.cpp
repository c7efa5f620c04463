// The stints of a run from its run.log (run/run_history.hpp), on written logs in the format
// io/run_log.cpp gives spdlog ("[stamp] [info|warning|error] message"): a compress cut off by a
// kill (its last line cut mid-way), a resume that set a checkpoint aside first and was stopped by
// SIGTERM, a resume that failed before it began, a resume with a step limit below its step, and
// one that reached φ_stop; a start again after a stint killed before its first checkpoint; a
// failed resume right after a killed stint; an old log without opening or machine lines; odd
// lines. The same sequences from real processes: tests/test_run_status.cpp.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "run/run_history.hpp"
#include "util/json_writer.hpp"

using namespace dustdem;

TEST_CASE("run history: every stint's kind, times, steps, ending, threads, machine and version") {
  const std::vector<std::string> log = {
      "[2026-12-16 10:00:00.000] [info] dustdem 0.5.2: compressing /a/agg.h5 (4096 monomers, seed 5) into /r",
      "[2026-12-16 10:00:00.000] [info] material ice: t_c = 1.937e-10 s, F_c = 4.712e-08 N; dt = 0.1 t_c, k_n = 0.1, C_v = 3e-07, phi 0.0013 -> 0.3",
      "[2026-12-16 10:00:00.001] [info] machine: host box-1; CPU AMD EPYC 9R14 96-Core Processor; 1 rank(s) x 2 thread(s); dustdem 0.5.2",
      "[2026-12-16 10:00:30.000] [info] step 1000 phi 0.00140 P 0.05 Pa Z 2.0156 | 5752 steps/s 2.356e+07 particle-steps/s | ETA 1.4 h",
      "[2026-12-16 10:10:00.000] [info] snapshot /r/snapshots/phi_0.010.h5 (phi = 0.01000, step 2500)",
      "[2026-12-16 10:20:00.500] [info] step 3000 phi 0.0150 P 0.7 Pa Z 2.03 | 5752 steps/s 2.356e+07 particle-steps/s | ETA 1.0 h",
      "[2026-12-16 10:20:30.0",  // cut off by the kill
      "[2026-12-16 11:00:00.000] [info] resume /r: opening the newest valid checkpoint",
      "[2026-12-16 11:00:00.000] [warning] skipping unusable checkpoint (bad seal); renamed to /r/checkpoints/ckpt_2800.h5.corrupt",
      "[2026-12-16 11:00:00.000] [info] removed /r/checkpoints/.ckpt_3100.h5.tmp: a temporary checkpoint left by a writer that is gone",
      "[2026-12-16 11:00:01.000] [info] resuming /r from /r/checkpoints/ckpt_2500.h5 (step 2500, phi = 0.01000) to phi_stop = 0.3",
      "[2026-12-16 11:00:01.000] [info] machine: host box-2; CPU unknown CPU; 2 rank(s) x 1 thread(s); dustdem 0.5.3",
      "[2026-12-16 11:00:31.000] [info] step 2600 phi 0.0102 P 0.7 Pa Z 2.03 | 5752 steps/s 2.356e+07 particle-steps/s | ETA 1.0 h",
      "[2026-12-16 11:30:01.000] [info] 900 steps in 1800.00 s: 2.048e+06 particle-steps/s on 2 rank(s) x 1 thread(s)",
      "[2026-12-16 11:30:01.000] [info]   contact forces          1.000 s",
      "[2026-12-16 11:30:01.000] [info] stopped by signal 15 at step 3400 (phi = 0.01100); continue with: dustdem resume /r",
      "[2026-12-16 12:00:00.000] [info] resume /r: opening the newest valid checkpoint",
      "[2026-12-16 12:00:00.000] [error] /r/checkpoints/ckpt_3400.h5: checkpoint schema 9, this dustdem reads 3",
      "[2026-12-16 13:00:00.000] [info] resume /r: opening the newest valid checkpoint",
      "[2026-12-16 13:00:00.000] [info] resuming /r (step 9) from /r/checkpoints/ckpt_3400.h5 (step 3400, phi = 0.01100) to phi_stop = 0.3",
      "[2026-12-16 13:00:00.000] [info] machine: host box-2; CPU unknown CPU; 1 rank(s) x 1 thread(s); dustdem 0.5.3",
      "[2026-12-16 13:00:01.000] [info] 0 steps in 0.01 s: 0 particle-steps/s on 1 rank(s) x 1 thread(s)",
      "[2026-12-16 13:00:01.000] [info] stopped at the step limit 600 (phi = 0.01100); continue with: dustdem resume /r --max-steps N",
      "[2026-12-16 14:00:00.000] [info] resume /r: opening the newest valid checkpoint",
      "[2026-12-16 14:00:00.000] [info] resuming /r from /r/checkpoints/ckpt_3400.h5 (step 3400, phi = 0.01100) to phi_stop = 0.3",
      "[2026-12-16 14:00:00.000] [info] machine: host box-2; CPU unknown CPU; 1 rank(s) x 2 thread(s); dustdem 0.5.3",
      "[2026-12-16 16:00:00.000] [info] 96600 steps in 7200.00 s: 2.048e+06 particle-steps/s on 1 rank(s) x 2 thread(s)",
      "[2026-12-16 16:00:00.250] [info] reached phi_stop = 0.3 at step 100000 (phi = 0.30000)",
  };
  const RunHistory h = run_history(log);
  REQUIRE(h.stints.size() == 4);
  CHECK(h.resumes() == 3);
  CHECK(h.failed_starts == 1);

  const Stint& a = h.stints[0];
  CHECK(a.kind == "compress");
  CHECK(a.began == "2026-12-16 10:00:00.000");
  CHECK(a.ended == "2026-12-16 10:20:00.500");  // its last whole line; the skipped/removed lines are the next start's
  CHECK(a.seconds == doctest::Approx(1200.5).epsilon(1e-12));
  CHECK(a.first_step == 0);
  CHECK(a.last_step == 3000);
  CHECK(a.ending == "cut off");
  CHECK(a.workers == "1 rank(s) x 2 thread(s)");
  CHECK(a.machine == "host box-1; CPU AMD EPYC 9R14 96-Core Processor");
  CHECK(a.version == "0.5.2");

  const Stint& b = h.stints[1];
  CHECK(b.kind == "resume");
  CHECK(b.began == "2026-12-16 11:00:00.000");  // its opening line; the set-aside checkpoint is its business
  CHECK(b.seconds == doctest::Approx(1801.0).epsilon(1e-12));  // the failed start at 12:00 is not part of it
  CHECK(b.first_step == 2500);
  CHECK(b.last_step == 3400);
  CHECK(b.ending == "signal 15");
  CHECK(b.workers == "2 rank(s) x 1 thread(s)");
  CHECK(b.machine == "host box-2; CPU unknown CPU");
  CHECK(b.version == "0.5.3");

  const Stint& c = h.stints[2];  // resumed with a step limit below its step: stops where it was
  CHECK(c.kind == "resume");
  CHECK(c.began == "2026-12-16 13:00:00.000");
  CHECK(c.seconds == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(c.first_step == 3400);  // the last "(step " of the line: the directory's name holds one too
  CHECK(c.last_step == 3400);
  CHECK(c.ending == "step limit");
  CHECK(c.workers == "1 rank(s) x 1 thread(s)");
  CHECK(c.version == "0.5.3");

  const Stint& d = h.stints[3];
  CHECK(d.kind == "resume");
  CHECK(d.first_step == 3400);
  CHECK(d.last_step == 100000);
  CHECK(d.ending == "reached phi_stop");
  CHECK(d.seconds == doctest::Approx(7200.25).epsilon(1e-12));
  CHECK(d.workers == "1 rank(s) x 2 thread(s)");

  CHECK(h.seconds == doctest::Approx(1200.5 + 1801.0 + 1.0 + 7200.25).epsilon(1e-12));
}

TEST_CASE("run history: a start again after a kill before the first checkpoint; a failed resume after a kill; a stint under way") {
  const std::vector<std::string> log = {
      "[2026-12-16 10:00:00.000] [info] dustdem 0.5.2: compressing /a/agg.h5 (4096 monomers, seed 5) into /r",
      "[2026-12-16 10:00:00.000] [info] machine: host box-1; CPU x; 1 rank(s) x 1 thread(s); dustdem 0.5.2",
      "[2026-12-16 10:00:30.000] [info] step 1000 phi 0.00140 P 0.05 Pa Z 2.0156 | 5752 steps/s 2.356e+07 particle-steps/s | ETA 1.4 h",
      "[2026-12-16 11:00:00.000] [warning] resume /r: no checkpoint yet (the run stopped before its first one): it starts again from step 0 as /r/config.json describes it",
      "[2026-12-16 11:00:00.000] [info] dustdem 0.5.2: compressing /a/agg.h5 (4096 monomers, seed 5) into /r",
      "[2026-12-16 11:00:00.000] [info] machine: host box-1; CPU x; 1 rank(s) x 2 thread(s); dustdem 0.5.2",
      "[2026-12-16 11:20:00.000] [info] step 90000 phi 0.0100 P 0.05 Pa Z 2.0156 | 5752 steps/s 2.356e+07 particle-steps/s | ETA 1.4 h",
      "[2026-12-16 12:00:00.000] [info] resume /r: opening the newest valid checkpoint",
      "[2026-12-16 12:00:00.000] [error] /r/checkpoints/ckpt_80000.h5: cannot be opened (Permission denied)",
      "[2026-12-16 12:30:00.000] [info] resume /r: opening the newest valid checkpoint",
      "[2026-12-16 12:30:00.000] [info] resuming /r from /r/checkpoints/ckpt_80000.h5 (step 80000, phi = 0.00990) to phi_stop = 0.3",
      "[2026-12-16 12:40:00.000] [info] step 95000 phi 0.0101 P 0.05 Pa Z 2.0156 | 5752 steps/s 2.356e+07 particle-steps/s | ETA 1.4 h",
  };
  const RunHistory h = run_history(log);
  REQUIRE(h.stints.size() == 3);
  CHECK(h.failed_starts == 1);
  CHECK(h.stints[0].kind == "compress");
  CHECK(h.stints[0].ending == "cut off");
  CHECK(h.stints[0].seconds == doctest::Approx(30.0).epsilon(1e-12));
  CHECK(h.stints[1].kind == "start again");
  CHECK(h.stints[1].first_step == 0);
  CHECK(h.stints[1].last_step == 90000);
  CHECK(h.stints[1].ending == "cut off");  // the failed resume at 12:00 is not charged to it
  CHECK(h.stints[1].seconds == doctest::Approx(1200.0).epsilon(1e-12));
  CHECK(h.stints[1].workers == "1 rank(s) x 2 thread(s)");
  CHECK(h.stints[2].kind == "resume");
  CHECK(h.stints[2].first_step == 80000);
  CHECK(h.stints[2].last_step == 95000);
  CHECK(h.stints[2].ending == "cut off");  // or under way: dustdem status says "running" when the lock is held
  CHECK(h.seconds == doctest::Approx(30.0 + 1200.0 + 600.0).epsilon(1e-12));
}

TEST_CASE("run history: a log from before the machine lines (0.4) and an empty one") {
  const std::vector<std::string> log = {
      "[2026-12-16 17:28:24.710] [info] dustdem 0.4.0: compressing /a/agg.h5 (4096 monomers, seed 3) into /r",
      "[2026-12-16 17:28:54.710] [info] step 172575 phi 0.00140 P 0.05017 Pa Z 2.0156 | 5752 steps/s 2.356e+07 particle-steps/s | ETA 1.4 h",
      "[2026-12-16 18:20:49.176] [info] resuming /r from /r/checkpoints/ckpt_5940255.h5 (step 5940255, phi = 0.00396) to phi_stop = 0.3",
      "[2026-12-16 20:29:28.925] [info] 24037250 steps in 7719.75 s: 1.275e+07 particle-steps/s on 1 thread(s)",
      "[2026-12-16 20:29:28.925] [info] reached phi_stop = 0.3 at step 29977505 (phi = 0.30000)",
  };
  const RunHistory h = run_history(log);
  REQUIRE(h.stints.size() == 2);
  CHECK(h.stints[0].version == "0.4.0");
  CHECK(h.stints[0].machine.empty());
  CHECK(h.stints[0].workers.empty());
  CHECK(h.stints[0].last_step == 172575);
  CHECK(h.stints[0].seconds == doctest::Approx(30.0).epsilon(1e-12));
  CHECK(h.stints[1].workers == "1 thread(s)");
  CHECK(h.stints[1].last_step == 29977505);
  CHECK(h.stints[1].version.empty());
  CHECK(run_history({}).stints.empty());
  CHECK(run_history({"not a log line", "[2026-12-16 10:00:00.000] [info] step 5 phi 0.1 | 1 steps/s"}).stints.empty());
  // Odd lines: a stamp that is not one, a clock stepped back (no negative time), an endless number.
  const RunHistory odd = run_history({
      "[2026-12-16 10:00:00.000] [info] dustdem 0.5.2: compressing /a (8 monomers, seed 1) into /r",
      "[2026-12-16 1e:00:00.000] [info] step 7 phi 0.1 P 1 Pa Z 2 | 1 steps/s 1 particle-steps/s | ETA 1.0 h",
      "[nan] [info] step 8 phi 0.1 P 1 Pa Z 2 | 1 steps/s 1 particle-steps/s | ETA 1.0 h",
      "[2026-12-16 09:00:00.000] [info] step 99999999999999999999999 phi 0.1 P 1 Pa Z 2 | 1 steps/s 1 particle-steps/s | ETA 1.0 h",
      std::string("[2026-12-16 10:00:00.000] [info] \x1b[2J\xff\x00 binary"),
  });
  REQUIRE(odd.stints.size() == 1);
  CHECK(odd.stints[0].last_step == -1);
  CHECK(odd.stints[0].seconds == 0.0);
}

TEST_CASE("status --json text: bytes that are not UTF-8 become U+FFFD, UTF-8 stays") {
  const std::string r = "\xef\xbf\xbd";
  CHECK(valid_utf8("plain ascii; \"quoted\"") == "plain ascii; \"quoted\"");
  CHECK(valid_utf8("Intel\xae Xeon") == "Intel" + r + " Xeon");
  CHECK(valid_utf8("\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80") == "\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80");  // é € 😀
  CHECK(valid_utf8("\xc0\xaf") == r + r);                  // overlong
  CHECK(valid_utf8("\xed\xa0\x80") == r + r + r);          // a surrogate
  CHECK(valid_utf8("\xf4\x90\x80\x80") == r + r + r + r);  // past U+10FFFF
  CHECK(valid_utf8("ab\xe2\x82") == "ab" + r + r);         // cut short
  CHECK(json_text("a\x1b[2J\xff") == "\"a\\u001b[2J" + r + "\"");
}

TEST_CASE("run history: a resume that dies before 'resuming', an old log's failed resume, and the lock holder's stint") {
  const std::string compress = "[2026-12-16 10:00:00.000] [info] dustdem 0.5.2: compressing /a (8 monomers, seed 1) into /r";
  const std::string progress = "[2026-12-16 10:10:00.000] [info] step 100 phi 0.1 P 1 Pa Z 2 | 1 steps/s 1 particle-steps/s | ETA 1.0 h";
  // Killed while it read the checkpoints (or, under mpirun, another rank failed): opened, never resumed.
  const RunHistory dead = run_history({compress, progress, "[2026-12-16 11:00:00.000] [info] resume /r: opening the newest valid checkpoint",
                                       "[2026-12-16 12:00:00.000] [info] resume /r: opening the newest valid checkpoint",
                                       "[2026-12-16 12:00:01.000] [info] resuming /r from /r/checkpoints/ckpt_90.h5 (step 90, phi = 0.1) to phi_stop = 0.3",
                                       "[2026-12-16 12:30:00.000] [info] reached phi_stop = 0.3 at step 500 (phi = 0.30000)"});
  REQUIRE(dead.stints.size() == 2);
  CHECK(dead.failed_starts == 1);
  CHECK(dead.resumes() == 1);
  CHECK(dead.stints[1].first_step == 90);
  CHECK(dead.stints[1].ending == "reached phi_stop");
  // The same opening last in the log: dropped without a lock holder, "starting" with one that
  // took the lock before it; before the holder's lock the stint is a dead process's.
  const std::vector<std::string> opened = {compress, progress, "[2026-12-16 11:00:00.000] [info] resume /r: opening the newest valid checkpoint"};
  const double eleven = 1797418800.0;  // 2026-12-16 11:00:00 UTC
  const RunHistory gone = run_history(opened);
  CHECK(gone.stints.size() == 1);
  CHECK(gone.failed_starts == 1);
  CHECK(gone.stints[0].ending == "cut off");
  const RunHistory starting = run_history(opened, eleven - 1);
  REQUIRE(starting.stints.size() == 2);
  CHECK(starting.stints[1].ending == "starting");
  CHECK(starting.failed_starts == 0);
  CHECK(run_history({compress, progress}, eleven - 3600 - 1).stints[0].ending == "running");
  CHECK(run_history({compress, progress}, eleven).stints[0].ending == "cut off");  // the holder has written nothing yet
  // A log from before the opening line (0.4): a resume that set its checkpoints aside and failed.
  const RunHistory old = run_history({compress, progress,
                                      "[2026-12-16 11:00:00.000] [warning] skipping unusable checkpoint (cut); renamed to /r/checkpoints/ckpt_90.h5.corrupt",
                                      "[2026-12-16 11:00:00.000] [error] /r: no valid checkpoint (all 1 are corrupt)"});
  REQUIRE(old.stints.size() == 1);
  CHECK(old.failed_starts == 1);
  CHECK(old.stints[0].ending == "cut off");
  CHECK(old.stints[0].seconds == doctest::Approx(600.0).epsilon(1e-12));
}
