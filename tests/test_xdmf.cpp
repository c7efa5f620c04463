// run.xdmf and the network companions (issue 15): the XML, the line cells, the image points
// of contacts across a periodic face, and what happens with an unreadable snapshot.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <string>
#include <vector>

#include "io/h5.hpp"
#include "io/network_file.hpp"
#include "io/xdmf_file.hpp"
#include "test_paths.hpp"
#include "test_process.hpp"

using namespace dustdem;
namespace fs = std::filesystem;

namespace {

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// A snapshot written by hand in the snapshot schema: box L = 10, four particles stored out of
// id order. Contacts: 2–0 inside the box, 1–0 across the x face (x = −4.5 and 4.5: the
// minimum image of 0 seen from 1 is at x = −5.5), 3–1 across the x face only (dy = 4.6 is
// less than L/2).
struct HandSnapshot {
  double L = 10, t_tc = 100;
  std::int64_t step = 1000;
  std::vector<std::int64_t> id{2, 0, 1, 3};
  std::vector<double> position{3.5, 0, 0,  4.5, 0, 0,  -4.5, 0, 0,  4.0, 4.6, 1.0};
  std::vector<std::int64_t> contacts{2, 0,  1, 0,  3, 1};
  std::vector<double> xi{3, 4, 0,  0, 0, 0,  1, 0, 0}, zeta{0, 0, 2,  0, 0, 0,  0, 1, 1};
};

void write_hand_snapshot(const std::string& path, const HandSnapshot& h) {
  const std::size_t n = h.id.size(), nc = h.contacts.size() / 2;
  const auto f = h5::File::create(path);
  f.create_group("particles");
  f.write("particles/id", h.id, 1);
  f.write("particles/position", h.position, 3);
  f.write("particles/velocity", std::vector<double>(3 * n, 0.5), 3);
  f.write("particles/angular_velocity", std::vector<double>(3 * n, 0.0), 3);
  f.write("particles/radius", std::vector<double>(n, 0.5), 1);
  f.create_group("contacts");
  f.write("contacts/ids", h.contacts, 2);
  std::vector<double> fj;
  for (std::size_t c = 0; c < nc; ++c) fj.push_back(1e-6 * static_cast<double>(c + 1));
  f.write("contacts/x", std::vector<double>(nc, 0.9), 1);
  f.write("contacts/F_jkr", fj, 1);
  f.write("contacts/F_damp", std::vector<double>(nc, 0.0), 1);
  f.write("contacts/d", std::vector<double>(nc, 1.0), 1);
  f.write("contacts/phi_twist", std::vector<double>(nc, 0.0), 1);
  f.write("contacts/xi", h.xi, 3);
  f.write("contacts/zeta", h.zeta, 3);
  f.set("format", std::string("dustdem-snapshot"));
  f.set("schema_version", std::int64_t{1});
  f.set("step", h.step);
  f.set("t", h.t_tc * 1e-9);
  f.set("t_tc", h.t_tc);
  f.set("L", h.L);
  f.set("phi", 0.01);
  f.set("n", static_cast<std::int64_t>(n));
  f.set("n_contacts", static_cast<std::int64_t>(nc));
  f.set("r1", 0.5);
  f.set("Fc", 1e-5);
  f.set("delta0", 1e-3);
  f.set("c0", 0.9);
  f.set("E_kin_box", 0.0);
  f.set("E_kin_peculiar", 0.0);
}

std::string make_run(const std::string& name, const std::vector<HandSnapshot>& snaps, const std::vector<std::string>& tags) {
  const std::string dir = test_dir(name);
  fs::create_directories(dir + "/snapshots");
  for (std::size_t k = 0; k < snaps.size(); ++k) write_hand_snapshot(dir + "/snapshots/phi_" + tags[k] + ".h5", snaps[k]);
  return dir;
}

}  // namespace

TEST_CASE("network geometry: one line per contact, image points for contacts across faces") {
  const std::string dir = make_run("xdmf_geometry", {HandSnapshot{}}, {"0.010"});
  const auto net = read_snapshot_network(dir + "/snapshots/phi_0.010.h5");
  const auto& g = net.geometry;
  REQUIRE(g.n_contacts() == 3);
  CHECK(g.n_particles == 4);
  REQUIRE(g.n_images == 2);
  REQUIRE(g.points.size() == 3 * 6);
  // Rows: id 2 → 0, 0 → 1, 1 → 2, 3 → 3; images are points 4 and 5.
  CHECK(g.lines == std::vector<std::int64_t>{0, 1, 2, 4, 3, 5});
  CHECK(g.image_of == std::vector<std::int64_t>{1, 2});
  // 0 seen from 1 (x = −4.5) across the x face: x_0 − L = −5.5; the line has length 1.
  CHECK(g.points[12] == doctest::Approx(-5.5));
  CHECK(g.points[13] == doctest::Approx(0.0));
  CHECK(g.points[14] == doctest::Approx(0.0));
  // 1 seen from 3 (4.0, 4.6, 1.0): only x shifts, (−4.5 + 10, 0, 0).
  CHECK(g.points[15] == doctest::Approx(5.5));
  CHECK(g.points[16] == doctest::Approx(0.0));
  CHECK(g.points[17] == doctest::Approx(0.0));
  CHECK(g.xi_norm == std::vector<double>{5, 0, 1});
  CHECK(g.zeta_norm[0] == doctest::Approx(2.0));
  CHECK(g.zeta_norm[2] == doctest::Approx(std::sqrt(2.0)));
}

TEST_CASE("network geometry: a corner contact shifts along two axes") {
  HandSnapshot h;
  // 3 near the +x/−y edge, 1 near the −x/+y edge: x_3 − x_1 = (9.4, −9.5, 0), shift (1, −1, 0).
  h.position = {3.5, 0, 0,  4.5, 0, 0,  -4.6, 4.7, 0,  4.8, -4.8, 0};
  h.contacts = {3, 1};
  h.xi = {0, 0, 0};
  h.zeta = {0, 0, 0};
  const std::string dir = make_run("xdmf_corner", {h}, {"0.010"});
  const auto g = read_snapshot_network(dir + "/snapshots/phi_0.010.h5").geometry;
  REQUIRE(g.n_images == 1);
  CHECK(g.lines == std::vector<std::int64_t>{3, 4});
  CHECK(g.points[12] == doctest::Approx(5.4));   // −4.6 + 10
  CHECK(g.points[13] == doctest::Approx(-5.3));  // 4.7 − 10
  CHECK(g.points[14] == doctest::Approx(0.0));
  // The drawn line is the minimum-image separation: length √(0.6² + 0.5²).
  CHECK(std::hypot(g.points[12] - 4.8, g.points[13] + 4.8) == doctest::Approx(std::hypot(0.6, 0.5)));
}

TEST_CASE("export_run_xdmf: temporal collection of every snapshot, companions on disk") {
  HandSnapshot a, b;
  b.t_tc = 250;
  b.step = 2500;
  b.L = 9;
  const std::string dir = make_run("xdmf_export", {b, a}, {"0.020", "0.010"});  // listed out of time order on purpose
  const auto report = export_run_xdmf(dir);
  CHECK(report.steps == 2);
  CHECK(report.network_files_written == 2);
  const std::string text = slurp(dir + "/run.xdmf");
  // Three temporal collections, each with one grid per snapshot; time in t_c, increasing.
  for (const char* kind : {"particles", "contacts", "box"})
    CHECK(count(text, std::string("<Grid Name=\"") + kind + "\" GridType=\"Collection\" CollectionType=\"Temporal\">") == 1);
  CHECK(count(text, "CollectionType=") == 3);
  CHECK(count(text, "<Time Value=\"100\"/>") == 3);
  CHECK(count(text, "<Time Value=\"250\"/>") == 3);
  CHECK(count(text, "<Time ") == 6);
  const auto t1 = text.find("<Time Value=\"100\"/>"), t2 = text.find("<Time Value=\"250\"/>");
  CHECK(t1 < t2);
  // Paths relative to the run directory.
  CHECK(text.find("snapshots/phi_0.010.h5:/particles/position") != std::string::npos);
  CHECK(text.find("snapshots/network/phi_0.010.network.h5:/points") != std::string::npos);
  CHECK(text.find("snapshots/phi_0.020.h5:/contacts/F_jkr") != std::string::npos);
  // Three contact lines on 6 network points, and the 12 box edges, per step.
  CHECK(count(text, "TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"3\"") == 2);
  CHECK(count(text, "Dimensions=\"6 3\"") == 2);
  CHECK(count(text, "TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"12\"") == 2);
  CHECK(text.find("-5 -5 -5 5 -5 -5") != std::string::npos);      // box corners of L = 10
  CHECK(text.find("-4.5 -4.5 -4.5 4.5 -4.5 -4.5") != std::string::npos);  // and of L = 9
  for (const char* name : {"F_jkr", "F_damp", "\"x\"", "phi_twist", "xi_norm", "zeta_norm"})
    CHECK(count(text, std::string("Name=") + (name[0] == '"' ? name : std::string("\"") + name + "\"") + " AttributeType=\"Scalar\" Center=\"Cell\"") == 2);
  for (const char* name : {"radius", "id", "velocity", "angular_velocity"})
    CHECK(count(text, std::string("Name=\"") + name + "\"") == 2);

  const auto f = h5::File::open_read(dir + "/snapshots/network/phi_0.010.network.h5");
  std::size_t rows = 0;
  const auto lines = f.read_int64s("lines", 2, &rows);
  CHECK(rows == 3);  // = n_contacts
  CHECK(lines == std::vector<std::int64_t>{0, 1, 2, 4, 3, 5});
  const auto points = f.read_doubles("points", 3, &rows);
  CHECK(rows == 6);
  CHECK(points[12] == doctest::Approx(-5.5));
  CHECK(f.get_string("snapshot") == "phi_0.010.h5");
  CHECK(f.get_int("snapshot_step") == 1000);
  CHECK(f.get_int("n_images") == 2);
  // No companion is taken for a snapshot by code listing snapshots/phi_*.h5.
  for (const auto& e : fs::directory_iterator(dir + "/snapshots"))
    if (e.is_regular_file()) CHECK(e.path().filename().string().find("network") == std::string::npos);
}

TEST_CASE("export_run_xdmf: an unreadable snapshot is named and nothing is written") {
  const std::string dir = make_run("xdmf_bad", {HandSnapshot{}}, {"0.010"});
  { std::ofstream(dir + "/snapshots/phi_0.020.h5") << "not hdf5"; }
  try {
    export_run_xdmf(dir);
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("phi_0.020.h5") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(dir + "/run.xdmf"));
  CHECK_FALSE(fs::exists(dir + "/snapshots/network"));
  CHECK_THROWS_WITH_AS(export_run_xdmf(dir + "/nope"), doctest::Contains("not a directory"), std::runtime_error);
  fs::create_directories(dir + "/empty");
  CHECK_THROWS_WITH_AS(export_run_xdmf(dir + "/empty"), doctest::Contains("no snapshots"), std::runtime_error);
}

TEST_CASE("update_run_xdmf: adds the new snapshot, remakes a stale companion, skips an unreadable one") {
  HandSnapshot a;
  const std::string dir = make_run("xdmf_update", {a}, {"0.010"});
  update_run_xdmf(dir);
  REQUIRE(fs::exists(dir + "/run.xdmf"));
  CHECK(count(slurp(dir + "/run.xdmf"), "<Time ") == 3);

  // A second snapshot appears, and the first is rewritten with one contact fewer (a resumed
  // run rewrites a snapshot): both companions must follow.
  HandSnapshot b;
  b.t_tc = 300;
  b.step = 3000;
  write_hand_snapshot(dir + "/snapshots/phi_0.020.h5", b);
  a.contacts = {2, 0,  1, 0};
  a.xi.resize(6);
  a.zeta.resize(6);
  a.step = 1001;
  fs::remove(dir + "/snapshots/phi_0.010.h5");
  write_hand_snapshot(dir + "/snapshots/phi_0.010.h5", a);
  { std::ofstream(dir + "/snapshots/phi_0.030.h5") << "truncated";  }
  update_run_xdmf(dir);  // must not throw
  const std::string text = slurp(dir + "/run.xdmf");
  CHECK(count(text, "<Time ") == 6);
  CHECK(text.find("phi_0.030") == std::string::npos);
  CHECK(count(text, "TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"2\"") == 1);
  CHECK(count(text, "TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"3\"") == 1);
  const auto info = read_network_file_info(dir + "/snapshots/network/phi_0.010.network.h5");
  REQUIRE(info);
  CHECK(info->snapshot_step == 1001);
  CHECK(info->n_contacts == 2);
  CHECK(info->n_images == 1);
  CHECK(fs::exists(dir + "/snapshots/network/phi_0.020.network.h5"));

  // A run directory with no snapshots folder: nothing to do, nothing thrown, nothing written.
  const std::string empty = test_dir("xdmf_update_empty");
  update_run_xdmf(empty);
  CHECK_FALSE(fs::exists(empty + "/run.xdmf"));
}

TEST_CASE("run_xdmf_text: a step without contacts has an empty network grid") {
  XdmfStep s;
  s.name = "phi_0.010";
  s.snapshot = "snapshots/phi_0.010.h5";
  s.network = "snapshots/network/phi_0.010.network.h5";
  s.L = 2;
  s.n_particles = 5;
  s.n_points = 5;
  const std::string text = run_xdmf_text({s});
  // Not left out: ParaView would show the previous step's network at this time.
  CHECK(count(text, "<Time Value=\"0\"/>") == 3);
  CHECK(text.find("<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"0\" NodesPerElement=\"1\"/>") != std::string::npos);
  CHECK(text.find("contacts/F_jkr") == std::string::npos);
  CHECK(text.find("-1 -1 -1 1 -1 -1") != std::string::npos);
  CHECK(text.find("Polyvertex\" NumberOfElements=\"5\"") != std::string::npos);
}

TEST_CASE("compress writes run.xdmf after each snapshot; export RUN_DIR --xdmf rebuilds the same file") {
  const std::string dir = test_dir("xdmf_cli");
  REQUIRE(run_dustdem("--log-level warn aggregate --n 128 --seed 2 -o " + dir + "/a.h5").rc == 0);
  REQUIRE(run_dustdem("--log-level warn compress " + dir + "/a.h5 -o " + dir + "/r --cv 1e-4 --kn 0.1 --phi-stop 0.021 --snapshot-phi 0.01,0.02 --threads 1").rc == 0);
  const std::string hook = slurp(dir + "/r/run.xdmf");
  CHECK(count(hook, "<Time ") == 6);  // 2 snapshots × 3 collections
  CHECK(fs::exists(dir + "/r/snapshots/network/phi_0.010.network.h5"));
  CHECK(fs::exists(dir + "/r/snapshots/network/phi_0.020.network.h5"));
  CHECK(fs::exists(dir + "/r/snapshots/phi_0.020.xdmf"));  // the per-snapshot files stay
  fs::remove(dir + "/r/run.xdmf");
  fs::remove_all(dir + "/r/snapshots/network");
  const auto ok = run_dustdem("export " + dir + "/r --xdmf");
  CHECK(ok.rc == 0);
  CHECK(ok.output.find("2 time steps") != std::string::npos);
  CHECK(slurp(dir + "/r/run.xdmf") == hook);
  // An aggregate file is not a run directory; --xdmf goes with neither LAMMPS option.
  const auto bad = run_dustdem("export " + dir + "/a.h5 --xdmf");
  CHECK(bad.rc != 0);
  CHECK(bad.output.find("not a directory") != std::string::npos);
  CHECK(count(bad.output, "\n") == 1);
  CHECK(run_dustdem("export " + dir + "/r --xdmf --lammps " + dir + "/x.dump").rc != 0);
  CHECK_FALSE(fs::exists(dir + "/x.dump"));
}
