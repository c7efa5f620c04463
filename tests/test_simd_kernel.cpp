// The vector contact kernel (kernels/contact_kernel_lanes.hpp) and the vector pass against the
// scalar reference (kernels/contact_kernel.hpp, evaluate_contacts_scalar), on random contacts of
// every kind: ordinary, past the sliding, rolling and twisting limits, just above x_break,
// breaking, past the y(x) table, turning by 0.2 rad or more in the step, made in this step, across the periodic boundary.
// Agreement: ≤ 1e-12 relative per value, with a floor of 1e-12 of the largest magnitude of that
// quantity in the set (a component that cancels to ~0 cannot be compared relatively).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string_view>
#include <tuple>
#include <vector>

#include "contact_kernel_lanes.hpp"
#include "engine/contact_force_pass.hpp"
#include "engine/contact_lifecycle.hpp"
#include "engine/verlet_candidates.hpp"
#include "engine/particle_fields.hpp"
#include "model/material.hpp"

using namespace dustdem;

namespace {

enum class Kind { Ordinary, Sliding, Rolling, Twisting, NearBreak, Breaking, PastTable, FastSpin, Count };

struct Setup {
  Material mat = Material::from(Material::preset("ice"));
  jkr::YTable table;
  ContactLaw law;
  Setup() {
    law.normal = {2 * mat.r1, mat.delta0, 1.0 / mat.delta0, mat.Fc, &table};
    law.damping = 0.1 * mat.m / mat.tc;
    law.dt = 0.1 * mat.tc;
    law.springs = mat.tangential_params();
    law.inelastic = true;
  }
};

// A random unit vector, and one perpendicular to n.
Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return normalized(Vec3{g(rng), g(rng), g(rng)});
}
Vec3 perpendicular(std::mt19937_64& rng, Vec3 n) {
  const Vec3 u = random_unit(rng);
  return normalized(u - dot(u, n) * n);
}
// One contact of the given kind: the pair vector, velocities and spring state.
struct RandomContact {
  ContactInput in;
  ContactState st;
};

RandomContact make_contact(const Setup& s, Kind kind, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  const tangential::Params& p = s.law.springs;
  double x = -0.7 + 3.7 * pos(rng);
  if (kind == Kind::NearBreak) x = jkr::x_break + 1e-3 * std::pow(pos(rng), 6.0);
  if (kind == Kind::Breaking) x = jkr::x_break - 1e-6 - 0.5 * pos(rng);
  if (kind == Kind::PastTable) x = s.table.x_max() + 1 + 5 * pos(rng);
  const Vec3 n_c = random_unit(rng);
  RandomContact c;
  c.in.r = (2 * s.mat.r1 - x * s.mat.delta0) * n_c;
  const double v_scale = s.mat.delta0 / s.mat.tc, w_scale = 0.01 / s.mat.tc;
  c.in.v = Vec3{u(rng), u(rng), u(rng)} * v_scale;
  c.in.w_a = Vec3{u(rng), u(rng), u(rng)} * w_scale;
  c.in.w_b = Vec3{u(rng), u(rng), u(rng)} * w_scale;
  // A particle that turns by 0.2-0.5 rad in the step: the lanes leave it to the scalar
  // kernel's sin and cos (turn_pointer past its series).
  if (kind == Kind::FastSpin) c.in.w_a = ((0.2 + 0.3 * pos(rng)) / s.law.dt) * random_unit(rng);
  // Lab pointers n_a = −n_c + e_a, n_b = n_c + e_b: e_a = −e_b slides, e_a = e_b rolls.
  const Vec3 t = perpendicular(rng, n_c);
  double slide = 0.3 * pos(rng) * p.zeta_crit / (2 * p.r1), roll = 0.3 * pos(rng) * p.xi_crit / (2 * p.R);
  if (kind == Kind::Sliding) slide = (1.2 + pos(rng)) * p.zeta_crit / (2 * p.r1);
  if (kind == Kind::Rolling) roll = (1.2 + pos(rng)) * p.xi_crit / (2 * p.R);
  const Vec3 t2 = perpendicular(rng, n_c);
  const Vec3 n_a = normalized(-1.0 * n_c + slide * t + roll * t2), n_b = normalized(n_c - slide * t + roll * t2);
  c.st.pointer_a = n_a;
  c.st.pointer_b = n_b;
  c.st.phi = (kind == Kind::Twisting ? 1.5 + 0.5 * pos(rng) : 0.5 * u(rng)) * p.phi_crit * (u(rng) < 0 ? -1 : 1);
  c.st.n_prev = normalized(n_c + 1e-3 * perpendicular(rng, n_c));
  return c;
}

void check_close(double a, double b, double floor, std::string_view what, std::size_t k) {
  const double tol = 1e-12 * std::max({std::fabs(a), std::fabs(b), floor});
  INFO(what << " of contact " << k << ": " << a << " vs " << b);
  CHECK(std::fabs(a - b) <= tol);
}

// The largest magnitude of a quantity over a set: the floor of its comparisons.
template <class F>
double largest(std::size_t n, F&& f) {
  double m = 0;
  for (std::size_t k = 0; k < n; ++k) m = std::max(m, std::fabs(f(k)));
  return m;
}

// Lane kernel of width V::size() against the scalar kernel, contact by contact.
template <class V>
void compare_lanes_with_scalar() {
  Setup s;
  std::mt19937_64 rng(20261216);
  constexpr std::size_t W = V::size();
  const std::size_t groups = 64, n = groups * W;
  std::vector<RandomContact> cs;
  for (std::size_t k = 0; k < n; ++k) cs.push_back(make_contact(s, static_cast<Kind>(rng() % static_cast<unsigned>(Kind::Count)), rng));
  std::vector<ContactOutput> ref(n);
  std::vector<ContactState> ref_state(n);
  std::vector<lanes::LaneOutput<V>> got(groups);
  std::vector<lanes::LaneState<V>> got_state(groups);
  for (std::size_t k = 0; k < n; ++k) {
    ref_state[k] = cs[k].st;
    ref[k] = evaluate_contact(s.law, cs[k].in, ref_state[k]);
  }
  for (std::size_t g = 0; g < groups; ++g) {
    auto lane = [&](auto f) { return V([&](auto i) { return f(cs[g * W + i]); }); };
    auto lane3 = [&](auto f) {
      return lanes::Vec3Lanes<V>{lane([&](const RandomContact& c) { return f(c).x; }), lane([&](const RandomContact& c) { return f(c).y; }),
                                 lane([&](const RandomContact& c) { return f(c).z; })};
    };
    const lanes::LaneInput<V> in{lane3([](const RandomContact& c) { return c.in.r; }), lane3([](const RandomContact& c) { return c.in.v; }),
                                 lane3([](const RandomContact& c) { return c.in.w_a; }), lane3([](const RandomContact& c) { return c.in.w_b; }),
                                 V(s.law.dt)};
    got_state[g] = {lane3([](const RandomContact& c) { return c.st.pointer_a; }), lane3([](const RandomContact& c) { return c.st.pointer_b; }),
                    lane([](const RandomContact& c) { return c.st.phi; }), lane3([](const RandomContact& c) { return c.st.n_prev; })};
    got[g] = lanes::evaluate_contact_lanes(s.law, in, got_state[g]);
  }
  const double F = largest(n, [&](std::size_t k) { return norm(ref[k].force_a); });
  const double T = largest(n, [&](std::size_t k) { return std::max(norm(ref[k].torque_a), norm(ref[k].torque_b)); });
  const double Fd = largest(n, [&](std::size_t k) { return ref[k].F_damp; });
  const double E = largest(n, [&](std::size_t k) { return ref[k].lost.roll + ref[k].lost.slide + ref[k].lost.twist; });
  std::size_t flagged = 0, corrected = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& o = got[k / W];
    const auto& st = got_state[k / W];
    const auto i = static_cast<int>(k % W);
    const bool fast_spin = std::max(dot(cs[k].in.w_a, cs[k].in.w_a), dot(cs[k].in.w_b, cs[k].in.w_b)) * 0.25 * s.law.dt * s.law.dt >= kSmallHalfAngle2;
    const bool scalar_path = ref[k].broken || ref[k].x > s.table.x_max() || fast_spin;
    INFO("contact " << k);
    REQUIRE(static_cast<bool>(o.scalar[i]) == scalar_path);  // the rare paths, and only they, are flagged
    check_close(o.d[i], ref[k].d, s.mat.r1, "d", k);
    check_close(o.x[i], ref[k].x, 1.0, "x", k);
    if (scalar_path) { ++flagged; continue; }
    check_close(o.F_jkr[i], ref[k].F_jkr, s.mat.Fc, "F_jkr", k);
    check_close(o.F_damp[i], ref[k].F_damp, Fd, "F_damp", k);
    check_close(o.force_a.x[i], ref[k].force_a.x, F, "force x", k);
    check_close(o.force_a.y[i], ref[k].force_a.y, F, "force y", k);
    check_close(o.force_a.z[i], ref[k].force_a.z, F, "force z", k);
    check_close(o.torque_a.x[i], ref[k].torque_a.x, T, "torque a x", k);
    check_close(o.torque_a.y[i], ref[k].torque_a.y, T, "torque a y", k);
    check_close(o.torque_a.z[i], ref[k].torque_a.z, T, "torque a z", k);
    check_close(o.torque_b.x[i], ref[k].torque_b.x, T, "torque b x", k);
    check_close(o.torque_b.y[i], ref[k].torque_b.y, T, "torque b y", k);
    check_close(o.torque_b.z[i], ref[k].torque_b.z, T, "torque b z", k);
    check_close(o.roll[i], ref[k].lost.roll, E, "rolling loss", k);
    check_close(o.slide[i], ref[k].lost.slide, E, "sliding loss", k);
    check_close(o.twist[i], ref[k].lost.twist, E, "twisting loss", k);
    CHECK(static_cast<bool>(o.moved[i]) == ref[k].lost.pointers_moved);
    corrected += ref[k].lost.pointers_moved || ref[k].lost.twist > 0;
    check_close(st.phi[i], ref_state[k].phi, s.law.springs.phi_crit, "phi", k);
    check_close(st.pointer_a.x[i], ref_state[k].pointer_a.x, 1.0, "pointer_a x", k);
    check_close(st.pointer_a.y[i], ref_state[k].pointer_a.y, 1.0, "pointer_a y", k);
    check_close(st.pointer_a.z[i], ref_state[k].pointer_a.z, 1.0, "pointer_a z", k);
    check_close(st.pointer_b.x[i], ref_state[k].pointer_b.x, 1.0, "pointer_b x", k);
    check_close(st.pointer_b.y[i], ref_state[k].pointer_b.y, 1.0, "pointer_b y", k);
    check_close(st.pointer_b.z[i], ref_state[k].pointer_b.z, 1.0, "pointer_b z", k);
    check_close(st.n_prev.x[i], ref_state[k].n_prev.x, 1.0, "n_prev x", k);
  }
  // The set holds every kind: flagged lanes and lanes corrected in vector form.
  CHECK(flagged > n / 10);
  CHECK(corrected > n / 10);
}

}  // namespace

TEST_CASE("vector kernel lanes agree with the scalar kernel (native width and narrower)") {
  SUBCASE("native") { compare_lanes_with_scalar<lanes::Doubles>(); }
  SUBCASE("4 lanes (AVX2 width)") { compare_lanes_with_scalar<lanes::stdx::fixed_size_simd<double, 4>>(); }
  SUBCASE("2 lanes (SSE2 width)") { compare_lanes_with_scalar<lanes::stdx::fixed_size_simd<double, 2>>(); }
  SUBCASE("1 lane") { compare_lanes_with_scalar<lanes::stdx::simd<double, lanes::stdx::simd_abi::scalar>>(); }
}

namespace {

// The vector pass against the scalar pass on nc random contacts, of random kinds or (`kinds`
// not empty) of these kinds in turn.
void compare_passes(std::size_t nc, const std::vector<Kind>& kinds) {
  Setup s;
  std::mt19937_64 rng(7);
  const double L = 200 * s.mat.r1;
  Particles p;
  p.resize(2 * nc);
  ContactMap c;
  std::uniform_real_distribution<double> pos(-0.5, 0.5);
  for (std::size_t k = 0; k < nc; ++k) {
    const Kind kind = kinds.empty() ? static_cast<Kind>(rng() % static_cast<unsigned>(Kind::Count)) : kinds[k % kinds.size()];
    const RandomContact rc = make_contact(s, kind, rng);
    const auto a = static_cast<std::int32_t>(2 * k), b = static_cast<std::int32_t>(2 * k + 1);
    // Every fifth pair straddles the periodic boundary (minimum image and the L̇ s term).
    const Vec3 xb = k % 5 == 0 ? Vec3{0.5 * L - 1e-7, pos(rng) * L, pos(rng) * L} : Vec3{pos(rng) * L, pos(rng) * L, pos(rng) * L} * 0.9;
    Vec3 xa = xb + rc.in.r;
    xa = xa - L * Vec3{std::floor(xa.x / L + 0.5), std::floor(xa.y / L + 0.5), std::floor(xa.z / L + 0.5)};
    const Vec3 va = 0.5 * rc.in.v, vb = -0.5 * rc.in.v;
    for (const auto& [i, x, v, w] : {std::tuple{a, xa, va, rc.in.w_a}, std::tuple{b, xb, vb, rc.in.w_b}}) {
      p.x[i] = x.x; p.y[i] = x.y; p.z[i] = x.z;
      p.vx[i] = v.x; p.vy[i] = v.y; p.vz[i] = v.z;
      p.wx[i] = w.x; p.wy[i] = w.y; p.wz[i] = w.z;
    }
    c.insert(pair_key(a, b), a, b, rc.st.pointer_a, rc.st.pointer_b, rc.st.phi, rc.st.n_prev);
  }
  const Domain dom(PeriodicBox{L, 1e-5, s.mat.tc}, L, 2048);
  const double Ldot = -2e-5 * L / s.mat.tc;
  const std::size_t first_new = nc - std::max<std::size_t>(1, nc / 25);  // the last slots were made in this step
  ContactMap c_ref = c, c_vec = c;
  SlotOutputs o_ref, o_vec;
  ForcePassSums init;
  init.roll = 1e-20;  // running sums continue
  const ForcePassSums ref = evaluate_contacts_scalar(s.law, p, c_ref, dom, Ldot, s.law.dt, first_new, o_ref, init);
  const ForcePassSums vec = evaluate_contacts(s.law, p, c_vec, dom, Ldot, s.law.dt, first_new, o_vec, init);
  REQUIRE(ref.broken > 0);
  CHECK(vec.broken == ref.broken);
  CHECK(vec.n_positive == ref.n_positive);
  CHECK(o_vec.broken == o_ref.broken);
  for (const auto& f : kSlotOutputFields) {
    const auto& a = o_ref.*f.member;
    const auto& b = o_vec.*f.member;
    const double floor = largest(nc, [&](std::size_t k) { return a[k]; });
    for (std::size_t k = 0; k < nc; ++k) check_close(b[k], a[k], floor, f.name, k);
  }
  // The end records the gather reads (SlotOutputs::ends) hold each pass's own fields, bit for
  // bit: end a [F, T_a, 0, 0], end b [−F, T_b, 0, 0].
  for (const SlotOutputs* o : {&o_ref, &o_vec}) {
    REQUIRE(o->ends.size() == 2 * SlotOutputs::kEndWidth * nc);
    std::size_t differ = 0;
    for (std::size_t k = 0; k < nc; ++k) {
      const double want[16] = {o->fx[k],  o->fy[k],  o->fz[k],  o->tax[k], o->tay[k], o->taz[k], 0, 0,
                               -o->fx[k], -o->fy[k], -o->fz[k], o->tbx[k], o->tby[k], o->tbz[k], 0, 0};
      differ += std::memcmp(want, o->ends.data() + 2 * SlotOutputs::kEndWidth * k, sizeof want) != 0 ? 1 : 0;
    }
    CHECK(differ == 0);
  }
  for (const auto& f : kContactFields) {
    const auto& a = c_ref.*f.member;
    const auto& b = c_vec.*f.member;
    const double floor = largest(nc, [&](std::size_t k) { return a[k]; });
    for (std::size_t k = 0; k < nc; ++k) check_close(b[k], a[k], floor, f.name, k);
  }
  // Sums are added in another order: compared to 1e-12 of the sum of the magnitudes.
  auto abs_sum = [&](auto f) {
    double t = 0;
    for (std::size_t k = 0; k < nc; ++k) t += std::fabs(f(k));
    return t;
  };
  check_close(vec.virial_jkr, ref.virial_jkr, abs_sum([&](std::size_t k) { return o_ref.d[k] * o_ref.F_jkr[k]; }), "virial_jkr", 0);
  check_close(vec.virial_damp, ref.virial_damp, abs_sum([&](std::size_t k) { return o_ref.d[k] * o_ref.F_damp[k]; }), "virial_damp", 0);
  check_close(vec.force_jkr, ref.force_jkr, abs_sum([&](std::size_t k) { return o_ref.F_jkr[k]; }), "force_jkr", 0);
  check_close(vec.force_positive, ref.force_positive, abs_sum([&](std::size_t k) { return o_ref.F_jkr[k]; }), "force_positive", 0);
  check_close(vec.damp, ref.damp, ref.damp, "damping loss", 0);
  check_close(vec.roll, ref.roll, ref.roll, "rolling loss", 0);
  check_close(vec.slide, ref.slide, ref.slide, "sliding loss", 0);
  check_close(vec.twist, ref.twist, ref.twist, "twisting loss", 0);
  if (nc < 100) return;  // too few to be sure of every kind
  CHECK(ref.slide > 0);
  CHECK(ref.roll > 1e-20);
  CHECK(ref.twist > 0);
}

}  // namespace

TEST_CASE("vector contact pass equals the scalar pass: outputs, spring state, sums, broken flags") {
  SUBCASE("1003 contacts: four blocks and a tail that is not a whole group of lanes") { compare_passes(1003, {}); }
  SUBCASE("fewer contacts than lanes: the pass on a padded copy") {
    compare_passes(std::max<std::size_t>(1, lanes::Doubles::size() - 1),
                   {Kind::Breaking, Kind::Sliding, Kind::Rolling, Kind::Twisting, Kind::Ordinary, Kind::NearBreak, Kind::FastSpin});
  }
}

TEST_CASE("a contact that breaks while its pair turns rigidly books U_N(x_break) and no spring energy") {
  // The pair turned rigidly by θ = 1e-3 rad in the step: its pointers were ∓n_c turned back by
  // that rotation, so once turned with the particles they lie along ∓n_c again and ξ = ζ = 0.
  // The removal books their springs with this step's pointers and normal (a removal that read
  // the pointers as they were before the turn would book ½ k_s (2 r1 θ)² ≈ 7 % of U_N(x_break)).
  Setup s;
  s.law.inelastic = false;  // the pointers stay as turned
  const double L = 200 * s.mat.r1, dt = s.law.dt;
  const Domain dom(PeriodicBox{L, 1e-5, s.mat.tc}, L, 2048);
  const Vec3 n_c = normalized(Vec3{0.3, -0.5, 0.8}), w = (1e-3 / dt) * normalized(Vec3{-0.6, 0.2, 0.4});
  const Quat back = step_rotation(-1.0 * w, dt);  // the step's rotation undone
  Particles p;
  p.resize(2);
  const Vec3 xa = (2 * s.mat.r1 - (jkr::x_break - 0.01) * s.mat.delta0) * n_c;  // past x_break
  p.x[0] = xa.x; p.y[0] = xa.y; p.z[0] = xa.z;
  for (std::size_t i = 0; i < 2; ++i) { p.wx[i] = w.x; p.wy[i] = w.y; p.wz[i] = w.z; }
  ContactMap c;
  c.insert(pair_key(0, 1), 0, 1, rotate_vector(back, -1.0 * n_c), rotate_vector(back, n_c), 0.0, rotate_vector(back, n_c));
  SlotOutputs out;
  const ForcePassSums sums = evaluate_contacts(s.law, p, c, dom, 0.0, dt, c.size(), out, {});
  REQUIRE(sums.broken == 1);
  REQUIRE(out.broken[0] == 1);
  VerletCandidates candidates(0.6 * s.mat.r1, 2.6 * s.mat.r1);
  Dissipation lost;
  remove_broken_contacts(s.law, p, c, out, dom, candidates, lost);
  CHECK(c.size() == 0);
  const double U_break = s.law.normal.potential_at_break();
  CHECK(std::fabs(lost.breaking - U_break) <= 1e-9 * std::fabs(U_break));
}

TEST_CASE("particle lanes: every field of every lane is the indexed particle's, bit for bit") {
  // The contact pass and the contact detection read both ends' state through these loads
  // (engine/particle_fields.hpp's particle_fields and the lanes' load_particles and
  // load_positions). Every field filled with its own values; indices in no order, with repeats.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  constexpr std::size_t n = 61;
  constexpr std::size_t W = lanes::Doubles::size();
  Particles p;
  p.resize(n);
  const std::vector<DoubleArray*> fields{&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz};
  for (auto* f : fields)
    for (auto& v : *f) v = u(rng);
  std::size_t wrong = 0, checked = 0;
  for (int round = 0; round < 50; ++round) {
    alignas(64) std::int32_t index[W];
    for (auto& i : index) i = static_cast<std::int32_t>(rng() % n);
    const lanes::ParticleLanes<lanes::Doubles> got = lanes::load_particles<lanes::Doubles>(particle_fields(p), index);
    const lanes::Vec3Lanes<lanes::Doubles> x = lanes::load_positions<lanes::Doubles>(particle_fields(p), index);
    const lanes::Doubles loaded[] = {got.x.x, got.x.y, got.x.z, got.v.x, got.v.y, got.v.z, got.w.x, got.w.y, got.w.z, x.x, x.y, x.z};
    for (std::size_t f = 0; f < std::size(loaded); ++f)
      for (std::size_t i = 0; i < W; ++i) {
        const double want = (*fields[f % fields.size()])[static_cast<std::size_t>(index[i])], have = loaded[f][i];
        if (std::memcmp(&want, &have, sizeof want) != 0) ++wrong;
        ++checked;
      }
  }
  INFO(checked << " lane values checked");
  CHECK(wrong == 0);
}

TEST_CASE("the y(x) table in the lanes: the native loads give the generic gathers' values bit for bit, and YTable::z's to 1e-13") {
  // Every node and three points inside every interval (the last one's clamped to x_max),
  // neighbouring lanes in neighbouring intervals: each lane's interval, its four coefficients
  // and their order (a transpose that swapped two lanes or two coefficients would fail here).
  // Only an AVX-512 build has the transposed loads; elsewhere both sides are the gathers.
  const jkr::YTable table;
  const auto c = table.coefficients();
  const double h = 1.0 / table.inv_h();
  std::vector<double> xs;
  for (const double f : {0.0, 0.25, 0.5, 0.999})
    for (int k = 0; k <= table.last_interval(); ++k) {
      const double sk = (k + f) * h;
      xs.push_back(std::min(table.x_max(), sk * sk + jkr::x_break_value));
    }
  while (xs.size() % 8 != 0) xs.push_back(table.x_max());
  using Native = lanes::Doubles;
  using Generic = lanes::stdx::fixed_size_simd<double, 8>;  // not the native type: the generic gathers
  if (Native::size() != 8) MESSAGE("no AVX-512 in this build: the transposed table loads are not tested here");
  const auto z_in_lanes = [&](auto lanes_of_type) {  // z of every x, W lanes at a time
    using W = decltype(lanes_of_type);
    std::vector<double> z(xs.size());
    for (std::size_t i = 0; i < xs.size(); i += W::size())
      lanes::jkr_z_lanes<W>(c, table.inv_h(), table.last_interval(), W(xs.data() + i, lanes::stdx::element_aligned))
          .copy_to(z.data() + i, lanes::stdx::element_aligned);
    return z;
  };
  const std::vector<double> native = z_in_lanes(Native{}), generic = z_in_lanes(Generic{});
  for (std::size_t i = 0; i < xs.size(); ++i) {
    INFO("x = " << xs[i]);
    REQUIRE(std::memcmp(&native[i], &generic[i], sizeof(double)) == 0);
    const double z = table.z(xs[i]);
    REQUIRE(std::abs(native[i] - z) <= 1e-13 * std::max(1.0, std::abs(z)));
  }
}
