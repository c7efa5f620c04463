// The physics a small compression must show (MODEL §8.5, §10.7, §10.9): the [A24] identity
// g ≈ 4c0/(⟨Z⟩φ), ⟨Z⟩ starting at 2(N−1)/N, and the energy ledger.
//
// Why this set-up: with touching bonds (MODEL §6.5) each bond releases 0.50 F_c δ0 as it
// relaxes and ~1e-16 J stays in the undamped tangential modes of a 2^10 aggregate for ~1e5 t_c;
// at φ ≈ 0.02 its kinetic pressure is 20–40 % of the small P of a 2^10 network. Bonds started at
// equilibrium leave only the motion the compression itself makes (∝ C_v); at C_v = 1e-6 that is
// a few per cent of P from φ = 0.02 on.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "aggregate/aggregate.hpp"
#include "aggregate/structure.hpp"
#include "io/aggregate_file.hpp"
#include "jkr.hpp"
#include "run/production_run.hpp"
#include "test_paths.hpp"

using namespace dustdem;

namespace {
std::vector<std::vector<double>> read_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}
enum Col { t_tc, phi, L_r1, P, P_jkr, P_damp, P_kin, Z, n_contacts, F_mean, F_mean_pos, n_pos, g, g_pred,
           E_kin, E_rot, U_normal, U_roll, U_slide, U_twist, W_damp, W_roll, W_slide, W_twist, W_break };
}  // namespace

TEST_CASE("2^10 BCCA, ice, C_v = 1e-6, k_n = 0.1, bonds at equilibrium, to phi = 0.03: identity, coordination, ledger") {
  const auto dir = test_dir("compression_physics");
  AggregateFile f;
  f.aggregate = generate_aggregate(AggregateType::Bcca, 1024, 1, 1e-7);
  f.material = Material::preset("ice");
  f.report = structure_report(f.aggregate);
  f.program_version = "test";
  write_aggregate_file(dir + "/agg.h5", f, false);
  RunConfig c;
  c.aggregate = dir + "/agg.h5";
  c.run_dir = dir + "/run";
  c.material = Material::preset("ice");
  c.cv = 1e-6;
  c.kn = 0.1;
  c.initial_bonds = "equilibrium";
  c.phi_stop = 0.03;
  c.snapshot_phi = {};
  c.progress_seconds = 1e9;
  c.checkpoint_minutes = 1e9;
  c.program_version = "test";
  REQUIRE(start_run(c, false).finished);
  const auto rows = read_rows(dir + "/run/timeseries.csv");
  const auto kinetic = read_rows(dir + "/run/kinetic_pressure.csv");  // t_tc, phi, P_kin, P_kin_box, flow_virial
  REQUIRE(rows.size() > 50);
  REQUIRE(kinetic.size() == rows.size());
  const Material m = Material::from(c.material);

  // ⟨Z⟩ starts at 2(N−1)/N: the first block holds the bonds and at most a few new contacts.
  CHECK(rows.front()[Z] == doctest::Approx(2.0 * 1023 / 1024).epsilon(5e-3));

  int checked = 0;
  double worst = 0;
  for (const auto& r : rows) {
    // Below φ ≈ 0.02 a 2^10 network's mean force crosses zero (|⟨F⟩| ~ 1e-5 F_c against a spread
    // of ~1e-3 F_c) and the d–F correlation of MODEL §8.5 dominates the ratio.
    if (r[phi] < 0.02) continue;
    CAPTURE(r[phi]);
    // Bookkeeping identity (MODEL §10.9): with the virial pressure the relation is exact to
    // within the d–F correlation, 2 %.
    const double g_virial = r[F_mean] / (std::numbers::pi * m.r1 * m.r1 * (r[P_jkr] + r[P_damp]));
    CHECK(std::fabs(g_virial / r[g_pred] - 1) < 0.02);
    // With the full pressure (kinetic part included) the [A24] prediction holds to 5 %.
    CHECK(std::fabs(r[g] / r[g_pred] - 1) < 0.05);
    worst = std::max(worst, std::fabs(r[g] / r[g_pred] - 1));
    ++checked;
  }
  MESSAGE(checked << " blocks with phi >= 0.02, worst |g/g_pred - 1| = " << worst);
  CHECK(checked > 20);

  // Energy ledger (MODEL §10.7) of the box-frame motion in the shrinking box, exactly:
  // −∫(P_jkr + P_damp + P_kin_box) dV = Δ(K + U) + ΣW − Δ[(L̇/L) Σ m x·v]
  // (the power of the images is (L̇/L)(Σ x_i·F_i − Σ d F) and Σ x·F = d/dt Σ m x·v − 2K; the
  // wrap jumps cancel). Start: at rest, every bond at x = 1.
  const double dt = c.dt_tc, B = static_cast<double>(c.block_steps());
  const double L0 = rows[0][L_r1] * m.r1 * std::exp(2 * c.cv * rows[0][t_tc]);
  const auto volume = [&](double t) { return std::pow(L0 * std::exp(-2 * c.cv * t), 3); };
  double work = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double P_box = rows[i][P_jkr] + rows[i][P_damp] + kinetic[i][3];
    work -= P_box * (volume((i + 1) * B * dt) - volume(i * B * dt));
  }
  const auto& last = rows.back();
  const double E0 = 1023 * jkr::potential_of_y(1.0) * m.Fc * m.delta0;
  const double E1 = last[E_kin] + last[E_rot] + last[U_normal] + last[U_roll] + last[U_slide] + last[U_twist];
  const double dissipated = last[W_damp] + last[W_roll] + last[W_slide] + last[W_twist] + last[W_break];
  const double boundary = kinetic.back()[4];
  MESSAGE("work " << work << " J, dE " << E1 - E0 << " J, dissipated " << dissipated << " J, boundary term " << boundary << " J");
  CHECK(work > 0);
  CHECK(std::fabs((E1 - E0 + dissipated - boundary) - work) < 5e-3 * work);  // 0.22 % measured; 1.06 % without the boundary term
}
