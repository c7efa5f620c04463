// The dustdem executable: subcommands, bad input gives one clear line and a non-zero exit.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_process.hpp"

namespace {

ProcessResult run(const std::string& args) { return run_dustdem(args); }

}  // namespace

TEST_CASE("material: presets, JSON keys, bad names and values") {
  const auto ice = run("material ice --json");
  CHECK(ice.rc == 0);
  for (const char* key : {"r1", "R", "E_star", "G_star", "a0", "delta0", "delta_c", "Fc", "tc", "m", "I", "c0", "k_r", "k_s",
                          "k_t", "xi_crit", "zeta_crit", "phi_crit", "E_roll"})
    CHECK(ice.output.find(std::string("\"") + key + "\":") != std::string::npos);
  CHECK(ice.output.find("\"a0\": 1.23712") != std::string::npos);
  const auto text = run("material glass");
  CHECK(text.rc == 0);
  CHECK(text.output.find("Pa") != std::string::npos);
  CHECK(run("material custom --gamma 0.1 --young 7e9 --poisson 0.25 --density 1000 --radius 1e-7").rc == 0);
  const auto incomplete = run("material custom --gamma 0.1");
  CHECK(incomplete.rc != 0);
  CHECK(incomplete.output.find("--young") != std::string::npos);
  const auto unknown = run("material copper");
  CHECK(unknown.rc != 0);
  CHECK(unknown.output.find("unknown preset 'copper'") != std::string::npos);
  for (const char* bad : {"--poisson 0.5", "--poisson -1", "--young -3", "--density 0", "--gamma nan", "--radius -1e-7"}) {
    CAPTURE(bad);
    const auto r = run(std::string("material ice ") + bad);
    CHECK(r.rc != 0);
    CHECK(r.output.find("material:") != std::string::npos);
  }
  CHECK(run("material ice --no-such-option").rc != 0);
  CHECK(run("no-such-command").rc != 0);
}

TEST_CASE("aggregate: writes a file; refuses to overwrite, bad N, unwritable paths, leaving nothing behind") {
  const auto dir = test_dir("cli_aggregate");
  const std::string out = dir + "/agg.h5";
  const auto ok = run("aggregate --n 256 --seed 3 -o " + out);
  CHECK(ok.rc == 0);
  CHECK(ok.output.find("fractal dimension") != std::string::npos);
  CHECK(std::filesystem::exists(out));
  const auto again = run("aggregate --n 256 --seed 3 -o " + out);
  CHECK(again.rc != 0);
  CHECK(again.output.find("--force") != std::string::npos);
  CHECK(run("aggregate --n 256 --seed 4 --force -o " + out).rc == 0);
  const auto not_pow2 = run("aggregate --n 300 -o " + dir + "/b.h5");
  CHECK(not_pow2.rc != 0);
  CHECK(not_pow2.output.find("2^k") != std::string::npos);
  CHECK(run("aggregate --n 1 --type bpca -o " + dir + "/c.h5").rc != 0);
  CHECK(run("aggregate --n 300 --type bpca -o " + dir + "/d.h5").rc == 0);
  const auto no_dir = run("aggregate --n 64 -o " + dir + "/missing/e.h5");
  CHECK(no_dir.rc != 0);
  CHECK(no_dir.output.find("does not exist") != std::string::npos);
  // Nothing partial: only the two complete files are in the folder.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) { ++files; CHECK(e.path().extension() == ".h5"); }
  CHECK(files == 2);
}

TEST_CASE("export: LAMMPS data file of an aggregate") {
  const auto dir = test_dir("cli_export");
  REQUIRE(run("aggregate --n 64 --seed 2 -o " + dir + "/a.h5").rc == 0);
  REQUIRE(run("export " + dir + "/a.h5 --lammps-data " + dir + "/a.data").rc == 0);
  std::ifstream in(dir + "/a.data");
  std::string line, all;
  int atom_lines = 0;
  bool in_atoms = false;
  while (std::getline(in, line)) {
    all += line + "\n";
    if (line.rfind("Atoms # sphere", 0) == 0) { in_atoms = true; continue; }
    if (in_atoms && !line.empty()) ++atom_lines;
  }
  CHECK(all.find("64 atoms") != std::string::npos);
  CHECK(all.find("xlo xhi") != std::string::npos);
  CHECK(atom_lines == 64);
  CHECK(run("export " + dir + "/a.h5 --lammps-data " + dir + "/a.data").rc != 0);  // exists
  std::ofstream(dir + "/junk.h5") << "junk";
  const auto junk = run("export " + dir + "/junk.h5 --lammps-data " + dir + "/j.data");
  CHECK(junk.rc != 0);
  CHECK(junk.output.find("junk.h5") != std::string::npos);
}

TEST_CASE("compress: SIGINT stops cleanly with a checkpoint; resume continues; SIGKILL while checkpointing leaves a resumable run") {
  const auto dir = test_dir("cli_signals");
  REQUIRE(run("aggregate --n 1024 --seed 2 -o " + dir + "/a.h5").rc == 0);
  const std::string compress = dustdem_binary() + " compress " + dir + "/a.h5 --cv 1e-6 --progress-seconds 0.5 ";
  const auto interrupted = run_shell("timeout --preserve-status -s INT 3 " + compress + "-o " + dir + "/int");
  CHECK(interrupted.rc == 0);
  CHECK(interrupted.output.find("stopped by signal 2") != std::string::npos);
  CHECK(interrupted.output.find("dustdem resume " + dir + "/int") != std::string::npos);
  const auto resumed = run("resume " + dir + "/int --max-steps 40000");
  CHECK(resumed.rc == 0);
  CHECK(resumed.output.find("resuming") != std::string::npos);
  // Checkpoints every ~6 ms of wall time: a SIGKILL after 2 s almost surely lands inside a write.
  const auto killed = run_shell("timeout -s KILL 2 " + compress + "--checkpoint-minutes 0.0001 -o " + dir + "/kill");
  CHECK(killed.rc != 0);
  const auto after_kill = run("resume " + dir + "/kill --max-steps 30000");
  CHECK(after_kill.rc == 0);
  CHECK(after_kill.output.find("stopped at the step limit 30000") != std::string::npos);
}

TEST_CASE("compress and resume: bad options give one clear line and a non-zero exit") {
  const auto dir = test_dir("cli_compress_bad");
  REQUIRE(run("aggregate --n 256 --seed 2 -o " + dir + "/a.h5").rc == 0);
  const std::string base = "compress " + dir + "/a.h5 -o " + dir + "/r ";
  const auto zero_cv = run(base + "--cv 0");
  CHECK(zero_cv.rc != 0);
  CHECK(zero_cv.output.find("--cv must be positive") != std::string::npos);
  const auto low_stop = run(base + "--phi-stop 0.0001");
  CHECK(low_stop.rc != 0);
  CHECK(low_stop.output.find("not above the starting filling factor") != std::string::npos);
  const auto big_dt = run(base + "--dt 0.9");
  CHECK(big_dt.rc != 0);
  CHECK(big_dt.output.find("stability limit") != std::string::npos);
  const auto radius = run(base + "--material ice --radius 2e-7");
  CHECK(radius.rc != 0);
  CHECK(radius.output.find("does not match the radius") != std::string::npos);
  const auto bonds = run(base + "--initial-bonds sideways");
  CHECK(bonds.rc != 0);
  CHECK(bonds.output.find("--initial-bonds") != std::string::npos);
  const auto junk = run("compress " + dir + "/missing.h5 -o " + dir + "/r2");
  CHECK(junk.rc != 0);
  CHECK(junk.output.find("missing.h5") != std::string::npos);
  REQUIRE(run(base + "--max-steps 100").rc == 0);
  CHECK(run(base + "--max-steps 100").rc != 0);  // holds results
  CHECK(run(base + "--max-steps 100 --force").rc == 0);
  const auto physics = run("resume " + dir + "/r --cv 2e-7");
  CHECK(physics.rc != 0);
  CHECK(physics.output.find("would change the physics") != std::string::npos);
  CHECK(run("resume " + dir + "/r --initial-bonds equilibrium").rc != 0);
  REQUIRE(run(base + "--max-steps 100 --force --initial-bonds equilibrium").rc == 0);
  CHECK(slurp(dir + "/r/config.json").find("\"initial_bonds\": \"equilibrium\"") != std::string::npos);
  const auto none = run("resume " + dir);
  CHECK(none.rc != 0);
  CHECK(none.output.find("no checkpoints") != std::string::npos);
}

TEST_CASE("export: a snapshot as a LAMMPS dump for OVITO") {
  const auto dir = test_dir("cli_dump");
  REQUIRE(run("aggregate --n 256 --seed 3 -o " + dir + "/a.h5").rc == 0);
  // This aggregate starts at φ0 = 0.0109: the snapshot must lie above it (a 0.01 one used to be
  // written at the first step, labelled with a φ the run never had).
  REQUIRE(run("compress " + dir + "/a.h5 -o " + dir + "/r --cv 1e-4 --kn 0.1 --phi-stop 0.0112 --snapshot-phi 0.011").rc == 0);
  const auto r = run("export " + dir + "/r/snapshots/phi_0.011.h5 --lammps " + dir + "/s.dump");
  CHECK(r.rc == 0);
  std::ifstream in(dir + "/s.dump");
  std::string line, all;
  int lines = 0;
  while (std::getline(in, line)) { all += line + "\n"; ++lines; }
  CHECK(all.find("ITEM: NUMBER OF ATOMS\n256\n") != std::string::npos);
  CHECK(all.find("ITEM: BOX BOUNDS pp pp pp") != std::string::npos);
  CHECK(all.find("ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz") != std::string::npos);
  CHECK(lines == 9 + 256);
  CHECK(run("export " + dir + "/a.h5 --lammps " + dir + "/bad.dump").rc != 0);  // an aggregate is not a snapshot
  CHECK(run("export " + dir + "/a.h5").rc != 0);
}

TEST_CASE("bench: the vector and the scalar reference contact pass run the same workload") {
  const auto dir = test_dir("cli_bench");
  REQUIRE(run("aggregate --n 512 --seed 5 -o " + dir + "/a.h5").rc == 0);
  const auto vec = run("bench " + dir + "/a.h5 --steps 50 --threads 1 --json");
  const auto ref = run("bench " + dir + "/a.h5 --steps 50 --threads 1 --json --scalar-kernel");
  REQUIRE(vec.rc == 0);
  REQUIRE(ref.rc == 0);
  // Same contacts after 250 steps (⟨Z⟩ and φ as printed, 6 digits): the two passes agree to round-off.
  const auto field = [](const std::string& json, const std::string& key) {
    const auto at = json.find("\"" + key + "\": ");
    REQUIRE(at != std::string::npos);
    return json.substr(at, json.find(',', at) - at);
  };
  CHECK(field(vec.output, "mean_Z") == field(ref.output, "mean_Z"));
  CHECK(field(vec.output, "phi") == field(ref.output, "phi"));
  CHECK(field(vec.output, "n") == "\"n\": 512");
  CHECK(run("bench " + dir + "/a.h5 --scalar-kernel=maybe").rc != 0);
}
