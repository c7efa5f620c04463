// Engine against analytic and reference physics: MODEL §10.3, §10.4, §10.7.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "aggregate/aggregate.hpp"
#include "engine_fixtures.hpp"

using namespace dustdem;
using namespace fixtures;

namespace {

// Two bonded spheres on the x axis at compression δ = x0 δ0, no springs.
Simulation normal_pair(double x0, double kn, double dt_tc) {
  SimulationConfig c = open_space(dt_tc, kn);
  c.springs = false;
  const Material& m = c.material;
  const double d = 2 * m.r1 - x0 * m.delta0;
  return Simulation(c, {{-d / 2, 0, 0}, {d / 2, 0, 0}}, {{0, 1}});
}

double separation(const Simulation& s) { return norm(position(s, 1) - position(s, 0)); }

}  // namespace

TEST_CASE("pair normal oscillation: period 6.307 t_c (MODEL §10.3)") {
  Simulation s = normal_pair(1.01, 0.0, 0.1);
  const Material& m = s.config().material;
  const double d_eq = 2 * m.r1 - m.delta0;
  std::vector<double> crossings;
  double prev = separation(s) - d_eq;
  for (int k = 1; k <= 2000; ++k) {
    s.step();
    const double cur = separation(s) - d_eq;
    if (prev < 0 && cur >= 0) crossings.push_back((k - 1 + prev / (prev - cur)) * 0.1);  // upward crossings, in t_c
    prev = cur;
  }
  REQUIRE(crossings.size() >= 10);
  const double period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  MESSAGE("period = " << period << " t_c");
  CHECK(period == doctest::Approx(6.307).epsilon(0.005));
}

TEST_CASE("pair normal oscillation with damping: amplitude decays as exp(-k_n t/t_c) (MODEL §10.3)") {
  const double kn = 0.01;
  Simulation s = normal_pair(1.01, kn, 0.1);
  const Material& m = s.config().material;
  const double d_eq = 2 * m.r1 - m.delta0;
  // Peaks of |d − d_eq| over successive half periods; fit ln(peak) vs t.
  std::vector<double> t_peak, ln_peak;
  double best = 0, t_best = 0;
  int sign = 0;
  for (int k = 1; k <= 20000; ++k) {
    s.step();
    const double dev = separation(s) - d_eq;
    const int sg = dev > 0 ? 1 : -1;
    if (sg != sign && sign != 0) {
      if (best > 0) { t_peak.push_back(t_best); ln_peak.push_back(std::log(best)); }
      best = 0;
    }
    sign = sg;
    if (std::fabs(dev) > best) { best = std::fabs(dev); t_best = k * 0.1; }
  }
  REQUIRE(t_peak.size() > 20);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const auto n = static_cast<double>(t_peak.size() - 2);
  for (std::size_t k = 1; k + 1 < t_peak.size(); ++k) {
    sx += t_peak[k]; sy += ln_peak[k]; sxx += t_peak[k] * t_peak[k]; sxy += t_peak[k] * ln_peak[k];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  MESSAGE("log-amplitude slope = " << slope << " per t_c (expected " << -kn << ")");
  CHECK(slope == doctest::Approx(-kn).epsilon(0.02));
}

namespace {

struct Collision {
  bool stuck;
  double restitution;
};

// Head-on collision at relative speed v (no damping, Δt = 0.01 t_c), MODEL §10.4.
Collision head_on(double v_rel) {
  SimulationConfig c = open_space(0.01, 0.0);
  const Material& m = c.material;
  // Two bonded dummies far away keep the "aggregate has bonds" rule; they never interact.
  const double gap = 2 * m.r1 + 0.002 * m.r1;
  std::vector<Vec3> x = {{-gap / 2, 0, 0}, {gap / 2, 0, 0}, {0, 100 * m.r1, 0}, {2 * m.r1, 100 * m.r1, 0}};
  Simulation s(c, x, {{2, 3}});
  set_velocity(s, 0, {v_rel / 2, 0, 0});
  set_velocity(s, 1, {-v_rel / 2, 0, 0});
  s.refresh_forces();
  const double tc = m.tc, period = 6.3 * tc;
  bool touched = false;
  for (int k = 0; k < 400000; ++k) {
    s.step();
    const double d = separation(s);
    if (d < 2 * m.r1) touched = true;
    if (touched && d > 2 * m.r1 + 2 * m.delta_c) {
      const double v_after = dot(velocity(s, 1) - velocity(s, 0), Vec3{1, 0, 0});
      return {false, v_after / v_rel};
    }
    if (touched && s.time() > 40 * period) return {true, 0.0};
  }
  return {true, 0.0};
}

}  // namespace

TEST_CASE("head-on collision: sticking threshold and restitution (MODEL §10.4)") {
  const double v_stick = 5.955;
  CHECK(head_on(0.98 * v_stick).stuck);
  const Collision fast = head_on(1.02 * v_stick);
  CHECK_FALSE(fast.stuck);
  for (double f : {1.5, 3.0}) {
    CAPTURE(f);
    const Collision c = head_on(f * v_stick);
    REQUIRE_FALSE(c.stuck);
    const double e_theory = std::sqrt(1 - 1 / (f * f));
    MESSAGE("e = " << c.restitution << " vs theory " << e_theory);
    CHECK(std::fabs(c.restitution - e_theory) < 0.005);
  }
}

TEST_CASE("bent 4-sphere chain matches the independent reference trajectory (MODEL §10.7)") {
  const auto ref = chain4();
  SimulationConfig c = open_space(0.1, 0.0);
  c.inelastic = false;
  Simulation s = chain4_simulation(ref, c);
  const double r1 = c.material.r1;
  const double E0 = s.energies().total();
  CHECK(E0 == doctest::Approx(ref["initial"]["energy_total"].num()).epsilon(1e-9));
  std::int64_t done = 0;
  for (std::size_t k = 0; k < ref["reference"].size(); ++k) {
    const auto& state = ref["reference"][k];
    const auto step = static_cast<std::int64_t>(state["step"].num());
    s.run(step - done);
    done = step;
    double worst = 0;
    for (std::int64_t id = 0; id < 4; ++id) worst = std::fmax(worst, norm(position(s, id) - vec(state["x"][id])));
    const double E = s.energies().total();
    MESSAGE("step " << step << ": max |dx| = " << worst / r1 << " r1, E - E_ref = " << E - state["energy_total"].num() << " J");
    if (step <= 2000) CHECK(worst < 1e-7 * r1);
    CHECK(std::fabs(E - E0) < 2 * ref["max_abs_energy_error_J"].num());
  }
}

namespace {
// Largest |E(t) − E(0)| of the chain over `tc_total` t_c.
double energy_error(double dt_tc, double tc_total, double* drift = nullptr) {
  const auto ref = chain4();
  SimulationConfig c = open_space(dt_tc, 0.0);
  c.inelastic = false;
  Simulation s = chain4_simulation(ref, c);
  const double E0 = s.energies().total();
  const auto steps = static_cast<std::int64_t>(std::llround(tc_total / dt_tc));
  double worst = 0, first_half = 0, second_half = 0;
  for (std::int64_t k = 1; k <= steps; ++k) {
    s.step();
    if (k % 10) continue;
    const double err = std::fabs(s.energies().total() - E0);
    worst = std::fmax(worst, err);
    (k <= steps / 2 ? first_half : second_half) = std::fmax(k <= steps / 2 ? first_half : second_half, err);
  }
  if (drift) *drift = second_half / first_half;
  return worst;
}
}  // namespace

TEST_CASE("energy: bounded error, no drift over 1e5 steps, error shrinking as dt^2 (MODEL §10.7)") {
  double drift = 0;
  const double e10 = energy_error(0.1, 1e4, &drift);  // 1e5 steps
  MESSAGE("max |dE| at dt = 0.1 t_c over 1e5 steps: " << e10 << " J; second-half/first-half = " << drift);
  CHECK(e10 < 1.5e-19);
  CHECK(drift < 1.5);  // no secular growth
  const double e05 = energy_error(0.05, 2000), e10s = energy_error(0.1, 2000), e025 = energy_error(0.025, 2000);
  MESSAGE("max |dE|: " << e10s << ", " << e05 << ", " << e025 << " J at dt = 0.1, 0.05, 0.025 t_c");
  CHECK(e10s / e05 == doctest::Approx(4.0).epsilon(0.25));
  CHECK(e05 / e025 == doctest::Approx(4.0).epsilon(0.25));
}

TEST_CASE("linear and angular momentum are conserved to round-off (damping and inelastic limits on)") {
  const auto ref = chain4();
  SimulationConfig c = open_space(0.1, 0.1);
  Simulation s = chain4_simulation(ref, c);
  // Spin the chain hard enough that the rolling/sliding/twisting limits are reached.
  for (std::int64_t id = 0; id < 4; ++id) set_velocity(s, id, velocity(s, id), (id % 2 ? -5e8 : 5e8) * Vec3{0.3, 0.5, 0.8});
  s.refresh_forces();
  const Vec3 P0 = s.linear_momentum(), L0 = s.angular_momentum();
  s.run(5000);
  const Dissipation& w = s.dissipation();
  MESSAGE("dissipated: roll " << w.roll << ", slide " << w.slide << ", twist " << w.twist << ", damp " << w.damp << " J");
  CHECK(w.roll + w.slide + w.twist > 0);
  const Material& m = c.material;
  const double p_scale = m.m * 1.0, l_scale = m.I * 5e8 + m.m * m.r1 * 1.0;
  CHECK(norm(s.linear_momentum() - P0) < 1e-12 * p_scale);
  CHECK(norm(s.angular_momentum() - L0) < 1e-12 * l_scale);
}

TEST_CASE("bonds started at equilibrium: every bond at x = 1, and no snap-in energy to keep") {
  const Aggregate agg = generate_aggregate(AggregateType::Bcca, 256, 3, 1e-7);
  SimulationConfig c;
  c.cv = 1e-12;  // the box is effectively fixed
  c.kn = 0.01;
  SimulationConfig eq = c;
  eq.bonds_at_equilibrium = true;
  Simulation touching(c, agg.positions, agg.bonds), relaxed(eq, agg.positions, agg.bonds);
  // Every bond sits at x = 1 to round-off (distances scaled by exactly 1/c0) and carries no force.
  const auto& x = relaxed.contact_x();
  REQUIRE(x.size() == 255);
  for (double xk : x) CHECK(xk == doctest::Approx(1.0).epsilon(1e-9));
  for (double xk : touching.contact_x()) CHECK(std::fabs(xk) < 1e-6);
  touching.run(5000);
  relaxed.run(5000);
  // Touching bonds release U(0) − U(1) = 0.50 F_c δ0 each; a part stays as motion after 500 t_c.
  const Material& m = touching.config().material;
  const double release = 255 * 0.5 * m.Fc * m.delta0;
  const double motion_touching = touching.energies().kinetic + touching.energies().rotational;
  const double motion_relaxed = relaxed.energies().kinetic + relaxed.energies().rotational;
  MESSAGE("motion after 500 t_c: touching " << motion_touching << " J, equilibrium " << motion_relaxed << " J, release " << release << " J");
  CHECK(motion_touching > 1e-3 * release);
  CHECK(motion_relaxed < 1e-2 * motion_touching);
}

// Physics debts of the engine refactor (issue: the engine as a house, step 8).

TEST_CASE("refresh_forces books no damping dissipation: no time passes") {
  Simulation s = normal_pair(1.0, 0.5, 0.1);
  set_velocity(s, 0, {1e-3, 0, 0});
  set_velocity(s, 1, {-1e-3, 0, 0});  // approaching: a damping force acts
  s.refresh_forces();
  s.refresh_forces();
  CHECK(s.dissipation().damp == 0.0);
  CHECK(s.sums().virial_damp != 0.0);  // the force is there, its work over no time is not
  s.step();
  CHECK(s.dissipation().damp > 0.0);
}

TEST_CASE("time is step x dt, not an accumulated sum (MODEL §6.1)") {
  Simulation s = normal_pair(1.0, 0.0, 0.1);
  const double dt = 0.1 * s.config().material.tc;
  for (int k = 0; k < 5000; ++k) s.step();
  CHECK(s.time() == 5000 * dt);
  CHECK(s.box_length() == s.box().length(5000 * dt));
}

TEST_CASE("a contact created in a step starts that step with zero twist (MODEL §4.3)") {
  SimulationConfig c = open_space(0.1, 0.0);
  const double r1 = c.material.r1, dt = 0.1 * c.material.tc;
  // 0-1 bonded; 2 approaches 0 along x while spinning about x (the contact normal).
  Simulation s(c, {{0, 0, 0}, {2 * r1, 0, 0}, {-2.05 * r1, 0, 0}}, {{0, 1}});
  set_velocity(s, 2, {0.01 * r1 / dt, 0, 0}, {1e-3 / dt, 0, 0});
  s.refresh_forces();
  int steps = 0;
  while (s.contacts().size() < 2 && steps < 100) { s.step(); ++steps; }
  REQUIRE(s.contacts().size() == 2);
  const auto twist_of_new = [&] {
    for (const auto& r : s.contact_records())
      if (r.id_b == 2) return r.phi;
    return -1.0;
  };
  CHECK(twist_of_new() == 0.0);  // all three displacements are zero at creation
  s.step();
  CHECK(std::fabs(twist_of_new()) == doctest::Approx(1e-3).epsilon(0.02));  // then it twists by Δω·n Δt per step
}
