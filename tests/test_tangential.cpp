// Tangential springs and inelastic limits with prescribed kinematics, MODEL §4, §10.5, §10.6.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "damping.hpp"
#include "model/material.hpp"
#include "quaternion.hpp"
#include "tangential.hpp"

using namespace dustdem;

namespace {

// Two spheres with fixed centres on the z axis (n_c = +e_z from j to i) at d = 2r1 − δ0,
// spun with prescribed angular velocities; the lab-frame pointers turn with them as in the
// engine (MODEL §4.1, turn_pointer).
struct PrescribedPair {
  Material mat = Material::from(Material::preset("ice"));
  tangential::Params p = mat.tangential_params();
  Vec3 n_c{0, 0, 1};
  double d = 2 * mat.r1 - mat.delta0;
  Vec3 pointer_i{0, 0, -1}, pointer_j{0, 0, 1};  // n_i = −n_c, n_j = +n_c at creation
  double phi = 0;
  tangential::Dissipation total;

  // One step: turn, twist, apply the limits, return the spring forces.
  tangential::ForceTorque step(Vec3 w_i, Vec3 w_j, double dt) {
    pointer_i = turn_pointer(pointer_i, w_i, dt);
    pointer_j = turn_pointer(pointer_j, w_j, dt);
    phi += tangential::twist_increment(w_i, w_j, n_c, n_c, dt);
    const auto lost = tangential::apply_inelastic_limits(p, n_c, pointer_i, pointer_j, phi);
    total.roll += lost.roll;
    total.slide += lost.slide;
    total.twist += lost.twist;
    return tangential::spring_forces(p, n_c, d, pointer_i, pointer_j, phi);
  }
  Vec3 n_i() const { return pointer_i; }
  Vec3 n_j() const { return pointer_j; }
};

}  // namespace

TEST_CASE("rolling saturates at xi_crit with torque k_r R xi_crit and dissipates as stated (§10.5)") {
  PrescribedPair pr;
  const double omega = 1e-3 / pr.mat.tc, dt = 0.1 * pr.mat.tc;
  const Vec3 e{1, 0, 0};
  const double R = pr.mat.R, xic = pr.mat.xi_crit, kr = pr.mat.k_r;
  double worst_zeta = 0, t = 0, E_at_quarter = -1, t_quarter = 0;
  bool elastic_checked = false;
  tangential::ForceTorque ft{};
  for (int k = 1; k <= 20000; ++k) {
    ft = pr.step(omega * e, -omega * e, dt);
    t = k * dt;
    const Vec3 xi = tangential::rolling_displacement(pr.p, pr.n_i(), pr.n_j());
    worst_zeta = std::fmax(worst_zeta, norm(tangential::sliding_displacement(pr.p, pr.n_i(), pr.n_j(), pr.n_c)));
    if (2 * R * std::sin(omega * t) < 0.9 * xic) {
      CHECK(norm(xi) == doctest::Approx(2 * R * std::sin(omega * t)).epsilon(1e-9));
      elastic_checked = true;
    } else if (2 * R * omega * t > 1.1 * xic) {
      REQUIRE(norm(xi) == doctest::Approx(xic).epsilon(1e-3));
    }
    // E_roll: the work to advance the rolling displacement by πR/2 in the plastic regime.
    if (E_at_quarter < 0 && 2 * R * omega * t > 2 * xic) { E_at_quarter = pr.total.roll; t_quarter = t; }
  }
  CHECK(elastic_checked);
  CHECK(worst_zeta < 1e-12 * pr.mat.r1);
  CHECK(norm(ft.torque_i) == doctest::Approx(kr * R * xic).epsilon(1e-3));
  CHECK(norm(ft.torque_i) == doctest::Approx(1.508e-16).epsilon(1e-3));
  CHECK(pr.total.roll == doctest::Approx(kr * xic * (2 * R * omega * t - xic)).epsilon(0.01));
  CHECK(pr.total.slide == 0.0);
  // Energy per πR/2 of rolling path after saturation.
  const double path = 2 * R * omega * (t - t_quarter);
  CHECK(path > std::numbers::pi * R / 2);
  const double per_quarter = (pr.total.roll - E_at_quarter) * (std::numbers::pi * R / 2) / path;
  CHECK(per_quarter == doctest::Approx(pr.mat.E_roll).epsilon(0.01));
  CHECK(pr.mat.E_roll == doctest::Approx(2.369e-16).epsilon(1e-3));
}

TEST_CASE("sliding saturates at zeta_crit with force k_s zeta_crit (§10.6)") {
  PrescribedPair pr;
  const double omega = 1e-3 / pr.mat.tc, dt = 0.1 * pr.mat.tc;
  const Vec3 e{1, 0, 0};
  const double r1 = pr.mat.r1, zc = pr.mat.zeta_crit, ks = pr.mat.k_s;
  double worst_xi = 0, t = 0;
  tangential::ForceTorque ft{};
  for (int k = 1; k <= 5000; ++k) {
    ft = pr.step(omega * e, omega * e, dt);
    t = k * dt;
    worst_xi = std::fmax(worst_xi, norm(tangential::rolling_displacement(pr.p, pr.n_i(), pr.n_j())));
    const double zeta = norm(tangential::sliding_displacement(pr.p, pr.n_i(), pr.n_j(), pr.n_c));
    if (2 * r1 * omega * t > 1.1 * zc) REQUIRE(zeta == doctest::Approx(zc).epsilon(1e-3));
    if (2 * r1 * std::sin(omega * t) < 0.9 * zc) CHECK(zeta == doctest::Approx(2 * r1 * std::sin(omega * t)).epsilon(1e-9));
  }
  CHECK(worst_xi < 1e-12 * r1);
  CHECK(norm(ft.force_i) == doctest::Approx(ks * zc).epsilon(0.01));
  CHECK(norm(ft.force_i) == doctest::Approx(3.410e-8).epsilon(0.01));
  CHECK(dot(ft.force_i, pr.n_c) == doctest::Approx(0.0).epsilon(1e-20));  // ⟂ n_c: no virial
  CHECK(pr.total.slide == doctest::Approx(ks * zc * (2 * r1 * omega * t - zc)).epsilon(0.01));
}

TEST_CASE("twisting saturates at phi_crit for both signs (§10.6)") {
  for (double sign : {+1.0, -1.0}) {
    CAPTURE(sign);
    PrescribedPair pr;
    const double omega = sign * 1e-3 / pr.mat.tc, dt = 0.1 * pr.mat.tc;
    tangential::ForceTorque ft{};
    for (int k = 1; k <= 2000; ++k) ft = pr.step(omega * pr.n_c, -omega * pr.n_c, dt);
    CHECK(pr.phi == doctest::Approx(sign * pr.mat.phi_crit).epsilon(1e-12));
    CHECK(norm(ft.torque_i) == doctest::Approx(pr.mat.k_t * pr.mat.phi_crit).epsilon(1e-6));
    CHECK(dot(ft.torque_i, pr.n_c) * sign < 0);  // restoring
    const double total_twist = 2 * std::fabs(omega) * 2000 * dt;
    CHECK(pr.total.twist == doctest::Approx(pr.mat.k_t * pr.mat.phi_crit * (total_twist - pr.mat.phi_crit)).epsilon(1e-3));
  }
}

TEST_CASE("Newton's third law and angular momentum balance for random configurations") {
  const Material mat = Material::from(Material::preset("ice"));
  const auto p = mat.tangential_params();
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const Vec3 n_c = normalized(Vec3{g(rng), g(rng), g(rng)});
    const double d = 2 * mat.r1 - mat.delta0 * (1 + 0.5 * g(rng));
    const Vec3 n_i = normalized(-n_c + 0.01 * Vec3{g(rng), g(rng), g(rng)});
    const Vec3 n_j = normalized(n_c + 0.01 * Vec3{g(rng), g(rng), g(rng)});
    const double phi = 0.01 * g(rng);
    const auto ft = tangential::spring_forces(p, n_c, d, n_i, n_j, phi);
    const Vec3 r_ij = d * n_c;  // x_i − x_j
    const Vec3 balance = ft.torque_i + ft.torque_j + cross(r_ij, ft.force_i);
    const double scale = p.k_s * mat.r1 * mat.r1 * 0.02;
    CHECK(norm(balance) < 1e-12 * scale);
    CHECK(std::fabs(dot(ft.force_i, n_c)) < 1e-10 * norm(ft.force_i) + 1e-30);  // round-off of the projection
  }
}

TEST_CASE("rigid co-rotation of the pair produces no spring displacement (objectivity)") {
  const Material mat = Material::from(Material::preset("ice"));
  const auto p = mat.tangential_params();
  const Vec3 w{0.3 / mat.tc, -0.5 / mat.tc, 0.8 / mat.tc};  // one rigid angular velocity
  const double dt = 0.01 * mat.tc, d = 2 * mat.r1 - mat.delta0;
  Quat q_body;
  const Vec3 n0 = normalized(Vec3{1, 2, 3});
  Vec3 n_i = -n0, n_j = n0;  // lab-frame pointers, turned with the spheres (turn_pointer)
  Vec3 n_prev = n0;
  double phi = 0;
  for (int k = 0; k < 5000; ++k) {
    n_i = turn_pointer(n_i, w, dt);
    n_j = turn_pointer(n_j, w, dt);
    q_body = normalized(multiply(step_rotation(w, dt), q_body));  // the pair axis rotates rigidly with them
    const Vec3 n_c = apply(rotation_matrix(q_body), n0);
    phi += tangential::twist_increment(w, w, n_prev, n_c, dt);
    n_prev = n_c;
    REQUIRE(norm(tangential::rolling_displacement(p, n_i, n_j)) < 1e-13 * mat.r1);
    REQUIRE(norm(tangential::sliding_displacement(p, n_i, n_j, n_c)) < 1e-13 * mat.r1);
    const auto ft = tangential::spring_forces(p, n_c, d, n_i, n_j, phi);
    REQUIRE(norm(ft.force_i) < 1e-12 * p.k_s * mat.r1);
  }
  CHECK(phi == 0.0);
}

TEST_CASE("damping force opposes the relative normal velocity (§3)") {
  const Material mat = Material::from(Material::preset("ice"));
  const double c = 0.01 * mat.m / mat.tc;
  CHECK(c == doctest::Approx(2.163e-10).epsilon(1e-3));
  CHECK(damping::normal_force(c, +1.0) == doctest::Approx(-c));  // separating → attractive
  CHECK(damping::normal_force(c, -2.0) == doctest::Approx(2 * c));
}

TEST_CASE("the step rotation's half-angle series equals sin and cos up to its limit (MODEL §4.2)") {
  const Vec3 axis = normalized(Vec3{0.3, -0.7, 0.2});
  const double dt = 1.0;
  for (double theta : {1e-6, 1e-3, 0.05, 0.1, 0.199}) {
    CAPTURE(theta);
    const Vec3 w = theta * axis;
    REQUIRE(0.25 * dot(w, w) * dt * dt < kSmallHalfAngle2);  // the series' range
    const Quat a = step_rotation(w, dt);
    const double half = 0.5 * theta, s = std::sin(half);
    const Quat b{std::cos(half), axis.x * s, axis.y * s, axis.z * s};
    CHECK(std::fabs(a.w - b.w) < 4e-16);
    CHECK(std::fabs(a.x - b.x) < 4e-16);
    CHECK(std::fabs(a.y - b.y) < 4e-16);
    CHECK(std::fabs(a.z - b.z) < 4e-16);
  }
  // Past 0.2 rad: sin and cos themselves.
  const Quat past = step_rotation(0.21 * axis, dt), exact = exact_step_rotation(0.21 * axis, dt);
  CHECK((past.w == exact.w && past.x == exact.x && past.y == exact.y && past.z == exact.z));
}

TEST_CASE("a lab-frame pointer turned every step stays the body-fixed pointer R(q) b (MODEL §4.1)") {
  // The engine keeps n in the lab frame and turns it by each step's rotation of its particle;
  // the body-frame form keeps b fixed and rotates q. The two are the same rotations, so they
  // agree to round-off over many steps, and n stays a unit vector. ω changes every step and one
  // step in 50 turns by 0.2-0.4 rad (sin and cos instead of the series).
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-1, 1);
  const double dt = 1.0;
  const Vec3 b = normalized(Vec3{0.2, -0.9, 0.4});
  Quat q = normalized(Quat{0.8, -0.2, 0.1, 0.5});
  Vec3 n = rotate_vector(q, b);
  double worst_gap = 0, worst_norm = 0;
  int exact_steps = 0;
  for (int k = 0; k < 200000; ++k) {
    const Vec3 dir = normalized(Vec3{u(rng), u(rng), u(rng)});
    const double theta = k % 50 == 0 ? 0.2 + 0.2 * std::fabs(u(rng)) : 1e-3 * std::fabs(u(rng));
    const Vec3 w = (theta / dt) * dir;
    exact_steps += !(0.25 * dot(w, w) * dt * dt < kSmallHalfAngle2);
    q = normalized(multiply(step_rotation(w, dt), q));  // the body-frame form: q turns, b stays
    n = turn_pointer(n, w, dt);
    worst_gap = std::max(worst_gap, norm(n - rotate_vector(q, b)));
    worst_norm = std::max(worst_norm, std::fabs(norm(n) - 1.0));
  }
  CHECK(exact_steps == 4000);
  CHECK(worst_gap < 1e-12);
  CHECK(worst_norm < 1e-15);
  // A step of Δt = 0 (a contact made in this step, a refresh) keeps the direction.
  const Vec3 m = turn_pointer(n, Vec3{3, -1, 2}, 0.0);
  CHECK(norm(m - n) < 1e-16);
  // A quarter turn about z takes x to y: the sense of the rotation (dq/dt = ½ ω ⊗ q).
  const Vec3 y = turn_pointer(Vec3{1, 0, 0}, Vec3{0, 0, std::numbers::pi / 2}, 1.0);
  CHECK(norm(y - Vec3{0, 1, 0}) < 1e-15);
}

TEST_CASE("the pointer move leaves the pointers alone where alpha is undefined (MODEL §4.5 robustness)") {
  // Past the limit by a displacement so small that |u|⁴ underflows (u_crit = 0): D_i D_j is 0,
  // α undefined; the move is skipped instead of writing NaN pointers.
  const Vec3 n_i = normalized(Vec3{0.01, 0.0, -1.0}), n_j = normalized(Vec3{0.0, 0.01, 1.0});
  Vec3 a = n_i, b = n_j;
  CHECK_FALSE(tangential::detail::move_pointers(Vec3{1e-80, 0.0, 0.0}, 0.0, 1e-7, -1.0, a, b));
  CHECK(a.x == n_i.x); CHECK(a.y == n_i.y); CHECK(a.z == n_i.z);
  CHECK(b.x == n_j.x); CHECK(b.y == n_j.y); CHECK(b.z == n_j.z);
  // At |u| = u_crit exactly nothing moves either; just past it the pointers move and stay unit.
  CHECK_FALSE(tangential::detail::move_pointers(Vec3{1e-9, 0.0, 0.0}, 1e-9, 1e-7, -1.0, a, b));
  CHECK(tangential::detail::move_pointers(Vec3{2e-9, 0.0, 0.0}, 1e-9, 1e-7, -1.0, a, b));
  CHECK(norm(a) == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(norm(b) == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(a.x < n_i.x);  // rolling: both pointers move against u
  CHECK(b.x < n_j.x);
}
