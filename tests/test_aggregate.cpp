// BCCA / BPCA generator and the aggregate file, MODEL §9, §10.8.
#include <doctest/doctest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "aggregate/aggregate.hpp"
#include "aggregate/structure.hpp"
#include "io/aggregate_file.hpp"
#include "io/h5.hpp"
#include "test_paths.hpp"

using namespace dustdem;

namespace {
constexpr double r1 = 1e-7;

void check_brute_force(const Aggregate& a) {
  const auto n = a.positions.size();
  double dmin = 1e300;
  std::size_t touching = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d = norm(a.positions[i] - a.positions[j]);
      dmin = std::fmin(dmin, d);
      if (std::fabs(d - 2 * r1) < 1e-9 * r1) ++touching;
    }
  CHECK(dmin >= 2 * r1 * (1 - 1e-12));
  CHECK(touching == n - 1);
  const ContactCheck c = check_contacts(a);
  CHECK(c.bonds_touch);
  CHECK(c.bonds_form_tree);
  CHECK(c.touching_equals_bonds);
  CHECK(c.min_distance == doctest::Approx(dmin).epsilon(1e-15));
}
}  // namespace

TEST_CASE("BCCA and BPCA: no overlap, N-1 touching pairs forming one tree (brute force, N <= 2^10)") {
  for (auto type : {AggregateType::Bcca, AggregateType::Bpca})
    for (std::int64_t n : {2, 4, 64, 1024})
      for (std::uint64_t seed : {1u, 7u}) {
        CAPTURE(n);
        CAPTURE(seed);
        const Aggregate a = generate_aggregate(type, n, seed, r1);
        REQUIRE(a.positions.size() == static_cast<std::size_t>(n));
        CHECK(a.bonds.size() == static_cast<std::size_t>(n - 1));
        check_brute_force(a);
        Vec3 com;
        for (const auto& p : a.positions) com += p;
        CHECK(norm((1.0 / n) * com) < 1e-12 * r1 * std::sqrt(n));
      }
}

TEST_CASE("BCCA 2^14: grid check of overlaps and the tree") {
  const Aggregate a = generate_aggregate(AggregateType::Bcca, 1 << 14, 3, r1);
  const ContactCheck c = check_contacts(a);
  CHECK(c.min_distance >= 2 * r1 * (1 - 1e-12));
  CHECK(c.touching_pairs == (1 << 14) - 1);
  CHECK(c.bonds_touch);
  CHECK(c.bonds_form_tree);
}

TEST_CASE("BCCA statistics over 8 seeds: D_f in [1.85, 2.0], R_g(2^12), R_g(2^14) as D_f ~ 1.9, k0 ~ 1.1 imply") {
  // Level-averaged ln R_g over the seeds, then one fit (MODEL §9).
  Aggregate pooled;
  pooled.radius = r1;
  double log_rg12 = 0, log_rg14 = 0;
  const int seeds = 8;
  for (int s = 1; s <= seeds; ++s) {
    const Aggregate a = generate_aggregate(AggregateType::Bcca, 1 << 14, 100 + s, r1);
    if (pooled.history_n.empty()) { pooled.history_n = a.history_n; pooled.history_rg.assign(a.history_n.size(), 0.0); }
    for (std::size_t k = 0; k < a.history_n.size(); ++k) pooled.history_rg[k] += std::log(a.history_rg[k]) / seeds;
    log_rg12 += std::log(a.history_rg[11] / r1) / seeds;
    log_rg14 += std::log(radius_of_gyration(a.positions) / r1) / seeds;
    const StructureReport r = structure_report(a);
    CHECK(r.fractal_dimension > 1.75);
    CHECK(r.fractal_dimension < 2.1);
  }
  for (auto& v : pooled.history_rg) v = std::exp(v);
  const StructureReport pr = structure_report(pooled);
  MESSAGE("pooled D_f = " << pr.fractal_dimension << ", k0 = " << pr.fractal_prefactor << ", R_g(2^12) = "
                          << std::exp(log_rg12) << " r1, R_g(2^14) = " << std::exp(log_rg14) << " r1");
  CHECK(pr.fractal_dimension >= 1.85);
  CHECK(pr.fractal_dimension <= 2.0);
  CHECK(std::exp(log_rg14) >= 120);
  CHECK(std::exp(log_rg14) <= 190);
  // (4096/1.1)^{1/1.9} = 75.7 r1; the 2^14 window 120-190 scaled by 4^{-1/1.9}: 58-92 r1.
  CHECK(std::exp(log_rg12) >= 58);
  CHECK(std::exp(log_rg12) <= 92);
}

TEST_CASE("BPCA fractal dimension is near 3") {
  double df = 0;
  for (int s = 1; s <= 4; ++s) df += structure_report(generate_aggregate(AggregateType::Bpca, 1 << 12, s, r1)).fractal_dimension / 4;
  MESSAGE("BPCA D_f = " << df);
  CHECK(df >= 2.8);
  CHECK(df <= 3.2);
}

TEST_CASE("deterministic: same seed gives identical positions on 1 and 2 threads") {
  omp_set_num_threads(1);
  const Aggregate a = generate_aggregate(AggregateType::Bcca, 1 << 12, 11, r1);
  omp_set_num_threads(2);
  const Aggregate b = generate_aggregate(AggregateType::Bcca, 1 << 12, 11, r1);
  REQUIRE(a.positions.size() == b.positions.size());
  bool same = true;
  for (std::size_t k = 0; k < a.positions.size(); ++k)
    same = same && a.positions[k].x == b.positions[k].x && a.positions[k].y == b.positions[k].y && a.positions[k].z == b.positions[k].z;
  CHECK(same);
  const Aggregate c = generate_aggregate(AggregateType::Bcca, 1 << 12, 12, r1);
  CHECK(c.positions[5].x != a.positions[5].x);
}

TEST_CASE("bad generator input is refused") {
  CHECK_THROWS_WITH_AS(generate_aggregate(AggregateType::Bcca, 1000, 1, r1), doctest::Contains("2^k"), std::invalid_argument);
  CHECK_THROWS_AS(generate_aggregate(AggregateType::Bcca, 1, 1, r1), std::invalid_argument);
  CHECK_THROWS_AS(generate_aggregate(AggregateType::Bpca, 0, 1, r1), std::invalid_argument);
  CHECK_NOTHROW(generate_aggregate(AggregateType::Bpca, 1000, 1, r1));
}

TEST_CASE("aggregate file: round trip, truncated and foreign files") {
  const auto dir = test_dir("aggregate_file");
  AggregateFile f;
  f.aggregate = generate_aggregate(AggregateType::Bcca, 256, 5, r1);
  f.material = Material::preset("ice");
  f.report = structure_report(f.aggregate);
  f.program_version = "test";
  const std::string path = dir + "/a.h5";
  write_aggregate_file(path, f, false);
  CHECK_THROWS_WITH_AS(write_aggregate_file(path, f, false), doctest::Contains("exists"), std::runtime_error);
  const AggregateFile g = read_aggregate_file(path);
  REQUIRE(g.aggregate.positions.size() == 256);
  for (std::size_t k = 0; k < 256; ++k) CHECK(g.aggregate.positions[k].y == f.aggregate.positions[k].y);
  CHECK(g.aggregate.bonds.size() == 255);
  CHECK(g.aggregate.bonds[17].i == f.aggregate.bonds[17].i);
  CHECK(g.aggregate.seed == 5);
  CHECK(g.aggregate.generator == "bcca");
  CHECK(g.material.young == f.material.young);
  CHECK(g.report.radius_of_gyration == f.report.radius_of_gyration);
  CHECK(g.report.fractal_dimension == f.report.fractal_dimension);
  {  // truncated copy
    const auto size = std::filesystem::file_size(path);
    std::filesystem::copy_file(path, dir + "/t.h5");
    std::filesystem::resize_file(dir + "/t.h5", size / 2);
    CHECK_THROWS_WITH_AS(read_aggregate_file(dir + "/t.h5"), doctest::Contains("t.h5"), std::runtime_error);
  }
  {  // a text file and a foreign HDF5 file
    std::ofstream(dir + "/x.h5") << "not hdf5\n";
    CHECK_THROWS_WITH_AS(read_aggregate_file(dir + "/x.h5"), doctest::Contains("not a readable HDF5"), std::runtime_error);
    { const auto h = h5::File::create(dir + "/foreign.h5"); h.write("data", std::vector<double>{1, 2, 3}, 1); }
    CHECK_THROWS_WITH_AS(read_aggregate_file(dir + "/foreign.h5"), doctest::Contains("not a dustdem aggregate"), std::runtime_error);
  }
  CHECK_THROWS_AS(read_aggregate_file(dir + "/missing.h5"), std::runtime_error);
}
