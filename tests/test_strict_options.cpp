// Strict options (issue 14, items 4-6): every bad compress or resume option is one line
// naming the option and the value, a non-zero exit, and nothing written; paths that a shell or
// JSON treat specially come out quoted or escaped.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "test_process.hpp"
#include "util/json_reader.hpp"

namespace fs = std::filesystem;

TEST_CASE("compress: each bad option value is refused naming the option and the value; nothing is written") {
  const auto dir = test_dir("strict_compress");
  REQUIRE(run_dustdem("aggregate --n 256 --seed 2 -o " + dir + "/a.h5").rc == 0);
  struct Bad {
    std::string args, option, value;
  };
  const std::vector<Bad> table = {
      {"--phi-stop nan", "--phi-stop", "nan"},
      {"--phi-stop -1", "--phi-stop", "-1"},
      {"--phi-stop 0", "--phi-stop", "0"},
      {"--phi-stop 0.8", "--phi-stop", "0.8"},
      {"--phi-stop inf", "--phi-stop", "inf"},
      {"--snapshot-phi -1", "--snapshot-phi", "-1"},
      {"--snapshot-phi nan", "--snapshot-phi", "nan"},
      {"--snapshot-phi 0", "--snapshot-phi", "0"},
      {"--snapshot-phi 0.02,nan,0.03", "--snapshot-phi", "nan"},
      {"--snapshot-phi 0.02,,0.03", "--snapshot-phi", "''"},
      {"--snapshot-phi 0.02,x", "--snapshot-phi", "'x'"},
      {"--snapshot-phi 0.6", "--snapshot-phi", "0.6"},     // above --phi-stop 0.5
      {"--snapshot-phi 0.005", "--snapshot-phi", "0.005"}, // below the aggregate's φ0 = 0.0122
      {"--snapshot-phi 0.1,0.1004", "--snapshot-phi", "0.1004"},  // both phi_0.100.h5
      {"--checkpoint-minutes nan", "--checkpoint-minutes", "nan"},
      {"--checkpoint-minutes 0", "--checkpoint-minutes", "0"},
      {"--checkpoint-minutes -5", "--checkpoint-minutes", "-5"},
      {"--progress-seconds nan", "--progress-seconds", "nan"},
      {"--progress-seconds 0", "--progress-seconds", "0"},
      {"--average-window nan", "--average-window", "nan"},
      {"--average-window 0", "--average-window", "0"},
      {"--average-window 1e18", "--average-window", "1e+18"},
      {"--average-window 0.01", "--average-window", "0.01"},  // shorter than one step
      {"--dt nan", "--dt", "nan"},
      {"--dt 0", "--dt", "0"},
      {"--dt -0.1", "--dt", "-0.1"},
      {"--dt 1e-300", "--dt", "1e-300"},
      {"--kn nan", "--kn", "nan"},
      {"--kn -1", "--kn", "-1"},
      {"--cv nan", "--cv", "nan"},
      {"--cv 0", "--cv", "0"},
      {"--cv -1e-7", "--cv", "-1e-07"},
      {"--cv inf", "--cv", "inf"},
      {"--skin nan", "--skin", "nan"},
      {"--skin 0", "--skin", "0"},
      {"--skin 5", "--skin", "5"},
      {"--sample-every 0", "--sample-every", "0"},
      {"--sample-every 11", "--sample-every", "11"},
  };
  for (const Bad& bad : table) {
    CAPTURE(bad.args);
    // (--max-steps: a value that slipped through would not run for long.)
    const auto r = run_dustdem("compress " + dir + "/a.h5 -o " + dir + "/r --max-steps 20 " + bad.args);
    CHECK(r.rc != 0);
    CHECK(r.output.find(bad.option) != std::string::npos);
    CHECK(r.output.find(bad.value) != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(r.output.size() < 300);  // no 300-digit numbers
    CHECK_FALSE(fs::exists(dir + "/r"));
  }
  // The empty list is no snapshots; the others are sorted and repeats dropped.
  REQUIRE(run_dustdem("compress " + dir + "/a.h5 -o " + dir + "/none --max-steps 10 --snapshot-phi ''").rc == 0);
  CHECK(mini_json::Parser(slurp(dir + "/none/config.json")).parse()["snapshot_phi"].size() == 0);
  REQUIRE(run_dustdem("compress " + dir + "/a.h5 -o " + dir + "/sorted --max-steps 10 --snapshot-phi 0.3,0.02,0.3").rc == 0);
  const auto phis = mini_json::Parser(slurp(dir + "/sorted/config.json")).parse()["snapshot_phi"];
  REQUIRE(phis.size() == 2);
  CHECK(phis[0].num() == 0.02);
  CHECK(phis[1].num() == 0.3);
  // The default list is fitted to the aggregate: 0.01 lies below its φ0 and is dropped, not
  // written at the first step as if the run had reached it.
  REQUIRE(run_dustdem("compress " + dir + "/a.h5 -o " + dir + "/default --max-steps 10").rc == 0);
  CHECK(mini_json::Parser(slurp(dir + "/default/config.json")).parse()["snapshot_phi"][0].num() == 0.02);
  CHECK_FALSE(fs::exists(dir + "/default/snapshots/phi_0.010.h5"));
}

TEST_CASE("-o \"\" is refused and writes nothing into the current directory") {
  const auto dir = test_dir("strict_empty_output");
  REQUIRE(run_dustdem("aggregate --n 64 --seed 2 -o " + dir + "/a.h5").rc == 0);
  const auto r = run_shell("cd " + dir + " && " + dustdem_binary() + " compress a.h5 -o '' --max-steps 10");
  CHECK(r.rc != 0);
  CHECK(r.output.find("-o/--output") != std::string::npos);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.path().filename() != "a.h5";
  CHECK(entries == 0);
}

TEST_CASE("resume --phi-stop nan, -1, 0, 0.9 is refused, not ignored") {
  const auto dir = test_dir("strict_resume");
  REQUIRE(run_dustdem("aggregate --n 64 --seed 2 -o " + dir + "/a.h5").rc == 0);
  REQUIRE(run_dustdem("compress " + dir + "/a.h5 -o " + dir + "/r --max-steps 10").rc == 0);
  const std::string log_before = slurp(dir + "/r/run.log");
  for (const char* bad : {"nan", "-1", "0", "0.9", "inf"}) {
    CAPTURE(bad);
    const auto r = run_dustdem("resume " + dir + "/r --max-steps 20 --phi-stop " + std::string(bad));
    CHECK(r.rc != 0);
    CHECK(r.output.find("--phi-stop") != std::string::npos);
    CHECK(r.output.find(std::string("got ") + bad) != std::string::npos);
  }
  CHECK(run_dustdem("resume " + dir + "/r --max-steps 20 --phi-stop 0.3").rc == 0);
}

TEST_CASE("a run directory with a space is quoted in the resume hint; a newline in its name is escaped in config.json") {
  const auto dir = test_dir("strict_paths");
  REQUIRE(run_dustdem("aggregate --n 64 --seed 2 -o " + dir + "/a.h5").rc == 0);
  const std::string spaced = dir + "/my run";
  const auto r = run_dustdem("compress " + dir + "/a.h5 -o " + sh_quoted(spaced) + " --max-steps 10");
  CHECK(r.rc == 0);
  CHECK(r.output.find("continue with: dustdem resume '" + spaced + "' --max-steps N") != std::string::npos);
  const std::string odd = dir + "/line\nbreak \"quoted\" \ttab";
  REQUIRE(run_dustdem("compress " + dir + "/a.h5 -o " + sh_quoted(odd) + " --max-steps 10").rc == 0);
  const std::string text = slurp(odd + "/config.json");
  for (char c : text) CHECK((c == '\n' || static_cast<unsigned char>(c) >= 0x20));  // control characters only as escapes
  CHECK(text.find("line\\nbreak \\\"quoted\\\" \\ttab") != std::string::npos);
  CHECK(mini_json::Parser(text).parse()["run_dir"].string == odd);
  // And it resumes (the checkpoint holds the same configuration).
  CHECK(run_dustdem("resume " + sh_quoted(odd) + " --max-steps 20").rc == 0);
}
