#include "run/block_averager.hpp"

#include <cmath>
#include <numbers>

namespace dustdem {

void BlockAverager::sample(const Simulation& sim) {
  const double L = sim.box_length(), V = L * L * L;
  const auto& s = sim.sums();
  const double nc = static_cast<double>(sim.total_contacts()), n = static_cast<double>(sim.total_particles());
  // MODEL §7: P = (2/3V) Σ ½ m w² + (1/3V) Σ d (F_N + F_D), parts kept apart; w is the
  // velocity relative to the mean flow of the shrinking box (the box-frame v of MODEL §7
  // would count the imposed flow as pressure: see Simulation::peculiar_v2). The box-frame
  // part is kept for the energy ledger.
  acc_.P_jkr += s.virial_jkr / (3 * V);
  acc_.P_damp += s.virial_damp / (3 * V);
  acc_.P_kin += 2 * sim.peculiar_kinetic_energy() / (3 * V);
  acc_.P_kin_box += 2 * sim.kinetic_energy() / (3 * V);
  acc_.Z += 2 * nc / n;  // MODEL §8.2
  acc_.n_contacts += nc;
  acc_.F_mean += nc > 0 ? s.force_jkr / nc : 0.0;  // MODEL §8.3, set C
  acc_.F_mean_pos += s.n_positive > 0 ? s.force_positive / static_cast<double>(s.n_positive) : 0.0;
  acc_.n_pos += static_cast<double>(s.n_positive);
  if (acc_.samples == 0) acc_.t_first = sim.time();
  acc_.t_last = sim.time();
  ++acc_.samples;
}

TimeSeriesRow BlockAverager::close(const Simulation& sim) {
  const Material& m = sim.config().material;
  const double k = static_cast<double>(acc_.samples);
  TimeSeriesRow r{};
  const double t_mid = 0.5 * (acc_.t_first + acc_.t_last);
  const double L_mid = sim.box().length(t_mid);
  r.t_tc = t_mid / m.tc;
  r.phi = 4.0 * std::numbers::pi * m.r1 * m.r1 * m.r1 * static_cast<double>(sim.total_particles()) / (3.0 * L_mid * L_mid * L_mid);
  r.L_r1 = L_mid / m.r1;
  r.P_jkr = acc_.P_jkr / k;
  r.P_damp = acc_.P_damp / k;
  r.P_kin = acc_.P_kin / k;
  r.P = r.P_jkr + r.P_damp + r.P_kin;
  r.P_kin_box = acc_.P_kin_box / k;
  r.flow_virial = sim.flow_virial();
  r.Z = acc_.Z / k;
  r.n_contacts = acc_.n_contacts / k;
  r.F_mean = acc_.F_mean / k;
  r.F_mean_pos = acc_.F_mean_pos / k;
  r.n_pos = acc_.n_pos / k;
  r.g = r.F_mean / (std::numbers::pi * m.r1 * m.r1 * r.P);  // MODEL §8.5
  r.g_pred = 4 * m.c0 / (r.Z * r.phi);
  const Energies e = sim.energies();
  r.E_kin = e.kinetic; r.E_rot = e.rotational; r.U_normal = e.normal; r.U_roll = e.roll; r.U_slide = e.slide; r.U_twist = e.twist;
  const Dissipation& w = sim.dissipation();
  r.W_damp = w.damp; r.W_roll = w.roll; r.W_slide = w.slide; r.W_twist = w.twist;
  r.W_break = w.breaking + w.snap_in;  // contact making and breaking together
  acc_ = {};
  return r;
}

std::optional<TimeSeriesRow> BlockAverager::observe(const Simulation& sim) {
  if (sim.step_count() % sample_every_ == 0) sample(sim);
  if (sim.step_count() % block_steps_ == 0 && acc_.samples > 0) return close(sim);
  return std::nullopt;
}

}  // namespace dustdem
