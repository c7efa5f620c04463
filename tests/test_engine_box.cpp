// Engine geometry: periodic images, boundary crossing, contact detection, determinism,
// bad input (MODEL §2, §5, §6).
#include <doctest/doctest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "aggregate/aggregate.hpp"
#include "analysis/kinetic_pressure.hpp"
#include "engine_fixtures.hpp"
#include "simd_lanes.hpp"
#include "util/random.hpp"

using namespace dustdem;
using namespace fixtures;

namespace {

Vec3 min_image(Vec3 r, double L) {
  return r - L * Vec3{std::round(r.x / L), std::round(r.y / L), std::round(r.z / L)};
}

// Every pair at d ≤ 2r1 must hold a contact; every contact must have d ≤ 2r1 + δ_c (MODEL §2).
void check_against_oracle(const Simulation& s) {
  const auto& p = s.particles();
  const Material& m = s.config().material;
  const double L = s.box_length();
  std::set<std::uint64_t> contacts(s.contacts().key.begin(), s.contacts().key.end());
  std::size_t touching = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = norm(min_image(Vec3{p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]}, L));
      const bool in = contacts.count(pair_key(p.id[i], p.id[j])) > 0;
      if (d <= 2 * m.r1) { ++touching; CHECK(in); }
      if (in) CHECK(d <= 2 * m.r1 + m.delta_c * (1 + 1e-9));
    }
  CHECK(contacts.size() >= touching);
}

}  // namespace

TEST_CASE("contact detection equals a brute-force oracle after random moves across boundaries") {
  const Aggregate agg = generate_aggregate(AggregateType::Bcca, 256, 9, 1e-7);
  SimulationConfig c;
  c.cv = 3e-4;  // a small box shrinking fast, so particles cross faces and meet images
  c.kn = 0.1;
  c.parallel_min = 0;
  c.box_length = 0;
  Simulation s(c, agg.positions, agg.bonds);
  Rng rng(5);
  for (std::size_t k = 0; k < s.particles().size(); ++k)
    set_velocity(s, s.particles().id[k], 0.5 * rng.unit_vector(), (1e7 * rng.uniform()) * rng.unit_vector());
  s.refresh_forces();
  const std::size_t initial = s.contacts().size();
  for (int round = 0; round < 10; ++round) {
    s.run(500);
    check_against_oracle(s);
  }
  MESSAGE("contacts " << initial << " -> " << s.contacts().size() << ", rebuilds " << s.rebuilds() << ", phi " << s.filling_factor());
  CHECK(s.rebuilds() > 1);
}

TEST_CASE("a pair straddling the periodic boundary evolves exactly like the same pair in the interior") {
  SimulationConfig c = open_space(0.1, 0.01);
  c.box_length = 20e-7;  // 20 r1
  const Material& m = c.material;
  const double d = 2 * m.r1 - 1.2 * m.delta0;
  const Vec3 axis = normalized(Vec3{1, 0.3, -0.2});
  const auto run_pair = [&](Vec3 centre) {
    std::vector<Vec3> x = {centre - (d / 2) * axis, centre + (d / 2) * axis};
    for (auto& xi : x) xi = min_image(xi, c.box_length);  // wrap into the box
    Simulation s(c, x, {{0, 1}});
    set_velocity(s, 0, {0.01, -0.02, 0.005}, {3e7, -1e7, 2e7});
    set_velocity(s, 1, {-0.01, 0.02, 0.0}, {-2e7, 1e7, 1e7});
    s.refresh_forces();
    s.run(3000);
    return std::pair{min_image(position(s, 1) - position(s, 0), c.box_length), velocity(s, 1) - velocity(s, 0)};
  };
  const auto [r_in, v_in] = run_pair({0, 0, 0});
  const auto [r_edge, v_edge] = run_pair({c.box_length / 2, c.box_length / 2, -c.box_length / 2});
  CHECK(norm(r_in - r_edge) < 1e-12 * m.r1);
  CHECK(norm(v_in - v_edge) < 1e-9 * norm(v_in));
}

TEST_CASE("boundary crossing: converted velocity, contacts and springs untouched") {
  SimulationConfig c;
  c.kn = 0;
  c.cv = 1e-3;
  c.box_length = 20e-7;
  const Material& m = c.material;
  const double d = 2 * m.r1 - m.delta0;  // equilibrium: no force
  const double x0 = c.box_length / 2 - 1.5 * m.r1;
  Simulation s(c, {{x0 - d, 0, 0}, {x0, 0, 0}}, {{0, 1}});
  const double v = 2.0;  // m/s along +x: particle 1 crosses the +x face within a few hundred steps
  set_velocity(s, 0, {v, 0, 0});
  set_velocity(s, 1, {v, 0, 0});
  s.refresh_forces();
  bool crossed = false;
  for (int k = 0; k < 5000 && !crossed; ++k) {
    const Vec3 before = velocity(s, 1);
    const double phi_before = s.contacts().phi[0];
    const double bx_before = s.contacts().pbx[0];
    s.step();
    if (position(s, 1).x < 0) {  // re-entered at the −x face
      crossed = true;
      // v −= L̇ (L̇ < 0): faster by |L̇|, up to the (tiny) force of this step.
      CHECK(velocity(s, 1).x - before.x == doctest::Approx(-s.box_rate()).epsilon(1e-3));
      CHECK(s.contacts().size() == 1);
      CHECK(s.contacts().phi[0] == phi_before);
      CHECK(s.contacts().pbx[0] == doctest::Approx(bx_before).epsilon(1e-12));
      CHECK(s.contact_x()[0] == doctest::Approx(1.0).epsilon(1e-3));
    }
  }
  CHECK(crossed);
}

namespace {
Simulation compressing_aggregate(int resort_every, double skin_r1 = 0.3) {
  const Aggregate agg = generate_aggregate(AggregateType::Bcca, 1024, 21, 1e-7);
  SimulationConfig c;
  c.cv = 2e-4;
  c.kn = 0.01;
  c.parallel_min = 0;  // exercise the threaded loops even at this size
  c.resort_every = resort_every;
  c.skin_r1 = skin_r1;
  return Simulation(c, agg.positions, agg.bonds);
}
bool bitwise_equal(const Particles& a, const Particles& b) {
  bool same = a.size() == b.size();
  for (std::size_t k = 0; same && k < a.size(); ++k)
    same = a.id[k] == b.id[k] && a.x[k] == b.x[k] && a.y[k] == b.y[k] && a.z[k] == b.z[k] && a.vx[k] == b.vx[k] &&
           a.wz[k] == b.wz[k] && a.tx[k] == b.tx[k];
  return same;
}
}  // namespace

TEST_CASE("1 thread vs 2 threads: bitwise identical after 1e4 steps of a compressing 2^10 aggregate") {
  omp_set_num_threads(1);
  Simulation one = compressing_aggregate(-1);
  one.run(10000);
  omp_set_num_threads(2);
  Simulation two = compressing_aggregate(-1);
  two.run(10000);
  MESSAGE("phi " << one.filling_factor() << ", contacts " << one.contacts().size() << ", rebuilds " << one.rebuilds());
  CHECK(bitwise_equal(one.particles(), two.particles()));
  CHECK(one.contacts().size() == two.contacts().size());
  CHECK(one.sums().virial_jkr == two.sums().virial_jkr);
  CHECK(one.dissipation().total() == two.dissipation().total());
  CHECK(one.contacts().size() > 1023);  // the compression has made new contacts
}

TEST_CASE("Domain::sum_blocks with a thread split: any shares give the even split's sums bit for bit") {
  // Terms of very different sizes, so the order of the additions shows in the last bits.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-30, 30);
  std::vector<double> v(100003);
  for (auto& x : v) x = std::exp(u(rng)) * (u(rng) < 0 ? -1 : 1);
  struct Sum {
    double x = 0;
    Sum& operator+=(const Sum& o) { x += o.x; return *this; }
  };
  std::vector<int> ran_on(v.size() / Domain::kBlock, -1);  // the thread that summed each block
  const auto block = [&](std::int64_t begin, std::int64_t end) {
    Sum s;
    for (std::int64_t k = begin; k < end; ++k) s.x += v[static_cast<std::size_t>(k)];
    ran_on[static_cast<std::size_t>(begin / Domain::kBlock)] = omp_get_thread_num();
    return s;
  };
  const Domain dom(PeriodicBox{1.0, 1e-5, 1.0}, 1.0, 0);
  const auto n = static_cast<std::int64_t>(v.size());
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const double serial = dom.sum_blocks(n, Sum{}, block).x;
  omp_set_num_threads(2);
  REQUIRE(omp_get_max_threads() == 2);
  ThreadSplit split;
  // Taught that thread 1 is nine times slower: it keeps about a tenth of the blocks.
  for (int k = 0; k < 40; ++k) {
    split.prepare(2, 390);
    split.record(0, 1.0 * static_cast<double>(split.bound(1)));
    split.record(1, 9.0 * static_cast<double>(390 - split.bound(1)));
    split.update();
  }
  split.prepare(2, 390);
  CHECK(split.bound(1) > 340);
  CHECK(split.bound(2) == 390);
  for (int round = 0; round < 20; ++round) {  // the shares now follow the real timings, whatever they are
    const double balanced = dom.sum_blocks(n, Sum{}, block, &split).x;
    REQUIRE(std::memcmp(&balanced, &serial, sizeof serial) == 0);
    // Each thread summed exactly its share (update() leaves the bounds that were used).
    std::size_t elsewhere = 0;
    for (std::size_t b = 0; b < ran_on.size(); ++b)
      elsewhere += ran_on[b] != (static_cast<std::int64_t>(b) < split.bound(1) ? 0 : 1);
    REQUIRE(elsewhere == 0);
    if (round == 0) CHECK(split.bound(1) > 340);  // the taught shares were used
  }
  CHECK(dom.sum_blocks(n, Sum{}, block).x == serial);
  omp_set_num_threads(before);
}

TEST_CASE("ThreadSplit: the shares move toward the faster thread, smoothed, and cover every block") {
  ThreadSplit split;
  split.prepare(2, 100);
  CHECK(split.bound(0) == 0);
  CHECK(split.bound(1) == 50);
  CHECK(split.bound(2) == 100);
  split.record(0, 1.0);  // 50 blocks in 1 s against 50 in 3 s
  split.record(1, 3.0);
  split.update();
  split.prepare(2, 100);
  CHECK(split.bound(1) == 55);  // 0.8 × 0.5 + 0.2 × 0.75 = 0.55
  split.update();               // no timings recorded: nothing learnt
  split.prepare(2, 100);
  CHECK(split.bound(1) == 55);
  split.prepare(3, 7);  // another thread count starts from equal shares
  CHECK(split.bound(1) == 2);
  CHECK(split.bound(2) == 5);
  CHECK(split.bound(3) == 7);
  // A thread without blocks keeps its share; the others still learn.
  split.prepare(3, 2);  // bounds 0, 1, 1, 2: thread 1 has none
  REQUIRE(split.bound(1) == split.bound(2));
  split.record(0, 1.0);
  split.record(2, 4.0);
  split.update();
  split.prepare(3, 1000);
  CHECK(split.bound(1) > 333 + 10);               // thread 0, four times faster, gained
  CHECK(std::abs(split.bound(2) - split.bound(1) - 333) <= 1);  // thread 1 kept its third
}

// The contact records (d, x, F_jkr, F_damp) kept only when asked for: the steps between are
// the same bit for bit, a record asked for is the one an every-step run has, and a stale one is
// never handed out (contact_x, contact_records and export_state throw instead).
TEST_CASE("contact records on request: the same bits as every step, and never stale") {
  Simulation every = compressing_aggregate(-1);
  Simulation asked = compressing_aggregate(-1);
  asked.keep_contact_records_on_request();
  const auto same_records = [&] {
    const auto a = every.contact_records(), b = asked.contact_records();
    bool same = a.size() == b.size() && !a.empty();
    for (std::size_t k = 0; same && k < a.size(); ++k)
      same = a[k].id_a == b[k].id_a && a[k].id_b == b[k].id_b && a[k].x == b[k].x && a[k].F_jkr == b[k].F_jkr &&
             a[k].F_damp == b[k].F_damp && a[k].d == b[k].d;
    return same;
  };
  CHECK(same_records());  // the first forces (a refresh) keep them
  for (int k = 0; k < 3000; ++k) {
    const double phi_next = asked.filling_factor_after_next_step();
    every.step();
    asked.step();
    REQUIRE(asked.filling_factor() == phi_next);  // exactly: the run loop plans its outputs by it
  }
  CHECK(bitwise_equal(every.particles(), asked.particles()));
  CHECK(every.dissipation().total() == asked.dissipation().total());
  CHECK_FALSE(asked.contact_records_current());
  CHECK_THROWS_WITH_AS(asked.contact_records(), doctest::Contains("contact records of this step were not kept"), std::logic_error);
  CHECK_THROWS_AS(asked.contact_x(), std::logic_error);
  CHECK_THROWS_WITH_AS(asked.export_state(), doctest::Contains("export_state at step 3000"), std::logic_error);
  asked.record_contacts_in_next_step();
  every.step();
  asked.step();
  CHECK(asked.contact_records_current());
  CHECK(same_records());
  CHECK(every.contact_x() == asked.contact_x());
  const EngineState a = every.export_state(), b = asked.export_state();
  for (const auto& f : kSlotOutputFields) CHECK((a.slot_outputs.*f.member) == (b.slot_outputs.*f.member));
  asked.step();  // one step, asked for once
  CHECK_THROWS_AS(asked.contact_records(), std::logic_error);
}

// What differs between two runs of the same physics that differ only in storage order, in
// the contacts' slot order and in when the neighbour list is rebuilt — as MPI ranks will —
// must not change a bit: each contact goes through the same kernel path wherever its slot
// is, and each particle sums its contacts in the order of the partners' ids.
TEST_CASE("storage order, slot order and rebuild schedule do not change the trajectory: bitwise, by id") {
  Simulation often = compressing_aggregate(10);          // re-sorted every 10 steps
  Simulation never = compressing_aggregate(0);           // never re-sorted: other slot order
  Simulation wide = compressing_aggregate(-1, 0.55);     // another skin: other rebuild steps
  for (Simulation* s : {&often, &never, &wide}) s->run(10000);
  CHECK(often.rebuilds() != wide.rebuilds());
  std::size_t differ = 0;
  for (const Simulation* s : {&never, &wide})
    for (std::int64_t id = 0; id < 1024; ++id) {
      const std::size_t i = index_of(often, id), j = index_of(*s, id);
      const Particles &a = often.particles(), &b = s->particles();
      const bool same = a.x[i] == b.x[j] && a.y[i] == b.y[j] && a.z[i] == b.z[j] && a.vx[i] == b.vx[j] && a.vy[i] == b.vy[j] &&
                        a.vz[i] == b.vz[j] && a.wx[i] == b.wx[j] && a.wy[i] == b.wy[j] && a.wz[i] == b.wz[j] &&
                        a.fx[i] == b.fx[j] && a.tx[i] == b.tx[j] && a.ty[i] == b.ty[j] && a.tz[i] == b.tz[j];
      differ += same ? 0 : 1;
    }
  CHECK(differ == 0);
  CHECK(often.contacts().size() == never.contacts().size());
  CHECK(often.contacts().size() == wide.contacts().size());
  CHECK(often.contacts().size() > 1023);  // the compression has made new contacts
  // The sums run over slots, so their rounding follows the slot order.
  CHECK(never.sums().virial_jkr == doctest::Approx(often.sums().virial_jkr).epsilon(1e-12));
  CHECK(wide.dissipation().total() == doctest::Approx(often.dissipation().total()).epsilon(1e-12));
}

TEST_CASE("bad initial state and configuration are refused before any step") {
  const Material m = Material::from(Material::preset("ice"));
  const double r1 = m.r1, d = 2 * r1;
  SimulationConfig c;
  c.box_length = 20 * r1;
  const std::vector<Vec3> pair = {{0, 0, 0}, {d, 0, 0}};
  CHECK_NOTHROW(Simulation(c, pair, {{0, 1}}));
  CHECK_THROWS_WITH_AS(Simulation(c, {{0, 0, 0}, {d - 3 * m.delta0, 0, 0}}, {{0, 1}}), doctest::Contains("overlap"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(Simulation(c, {{0, 0, 0}, {NAN, 0, 0}}, {{0, 1}}), doctest::Contains("not finite"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(Simulation(c, pair, {}), doctest::Contains("no bonds"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(Simulation(c, {{0, 0, 0}, {d + 2 * m.delta_c, 0, 0}}, {{0, 1}}), doctest::Contains("not touching"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(Simulation(c, pair, {{0, 5}}), doctest::Contains("does not name"), std::invalid_argument);
  SimulationConfig fast = c;
  fast.dt_tc = 0.8;
  CHECK_THROWS_WITH_AS(Simulation(fast, pair, {{0, 1}}), doctest::Contains("stability limit"), std::invalid_argument);
  CHECK(stable_dt_limit_tc(m) == doctest::Approx(0.528).epsilon(0.01));
  SimulationConfig neg = c;
  neg.cv = -1e-7;
  CHECK_THROWS_AS(Simulation(neg, pair, {{0, 1}}), std::invalid_argument);
  SimulationConfig tiny;  // the MODEL §6.5 box of a lone pair holds < 3 neighbour cells
  CHECK_THROWS_WITH_AS(Simulation(tiny, pair, {{0, 1}}), doctest::Contains("fewer than 3"), std::invalid_argument);
  SimulationConfig small = c;
  small.box_length = 1.5 * r1;
  CHECK_THROWS_WITH_AS(Simulation(small, pair, {{0, 1}}), doctest::Contains("outside the box"), std::invalid_argument);
}

TEST_CASE("a run that blows up stops naming the step and the particle") {
  SimulationConfig c = open_space(0.1, 0.0);
  const double d = 2 * c.material.r1;
  Simulation s(c, {{0, 0, 0}, {d, 0, 0}}, {{0, 1}});
  set_velocity(s, 1, {1e5, 0, 0});  // moves 19 r1 per step
  CHECK_THROWS_WITH_AS(s.step(), doctest::Contains("step 1: particle id 1"), std::runtime_error);
}

TEST_CASE("kinetic pressure: the mean flow of the shrinking box is not counted (MODEL §7, §12)") {
  const Aggregate agg = generate_aggregate(AggregateType::Bcca, 256, 5, 1e-7);
  SimulationConfig c;
  c.cv = 1e-3;  // a = L̇/L = −2 C_v/t_c ≈ −1e7 /s: a flow of ~10 m/s across the aggregate
  c.kn = 0.01;
  Simulation sim(c, agg.positions, agg.bonds);
  const double a = sim.box_rate() / sim.box_length();
  auto& p = sim.particles_mutable();
  const Vec3 drift{50, -20, 30};
  const auto set_flow = [&](double thermal) {
    for (std::size_t k = 0; k < p.size(); ++k) {
      // Thermal part: ± pairs so that it carries no momentum.
      const double w = (k % 2 == 0 ? 1.0 : -1.0) * thermal * (1.0 + 0.1 * static_cast<double>(k / 2));
      p.vx[k] = a * p.x[k] + drift.x + w;
      p.vy[k] = a * p.y[k] + drift.y - 0.5 * w;
      p.vz[k] = a * p.z[k] + drift.z;
    }
  };
  // Reference: the two-pass Σ ½ m |v − a x − ū|² of the state after the step (the analysis
  // code; with V = 1 m³ the pressure is 2/3 of the energy).
  const auto two_pass = [&]() {
    const auto& q = sim.particles();
    std::vector<double> x, v;
    for (std::size_t k = 0; k < q.size(); ++k) {
      x.insert(x.end(), {q.x[k], q.y[k], q.z[k]});
      v.insert(v.end(), {q.vx[k], q.vy[k], q.vz[k]});
    }
    return 1.5 * analysis::kinetic_pressure(x, v, sim.config().material.m, 1.0).peculiar;
  };
  const double m = sim.config().material.m;

  // Pure flow: the box-frame energy is large, the peculiar one only what one step of forces adds.
  set_flow(0.0);
  sim.refresh_forces();
  sim.step();
  CAPTURE(sim.kinetic_energy());
  CHECK(sim.kinetic_energy() > 0.5 * m * 256 * 2000);  // |drift|² = 3800 (m/s)²
  CHECK(sim.peculiar_kinetic_energy() < 1e-4 * sim.kinetic_energy());
  CHECK(sim.peculiar_kinetic_energy() == doctest::Approx(two_pass()).epsilon(1e-8));

  // Flow plus thermal motion: the thermal energy is what is left.
  set_flow(5.0);
  sim.refresh_forces();
  sim.step();
  double thermal = 0;
  for (std::size_t k = 0; k < 256; ++k) {
    const double w = 5.0 * (1.0 + 0.1 * static_cast<double>(k / 2));
    thermal += 0.5 * m * 1.25 * w * w;
  }
  CHECK(sim.peculiar_kinetic_energy() == doctest::Approx(two_pass()).epsilon(1e-8));
  // The fitted flow takes up the thermal motion's chance correlation with x: ~1/N per axis.
  CHECK(sim.peculiar_kinetic_energy() == doctest::Approx(thermal).epsilon(0.02));
}

// The detection's lanes (VerletCandidates::take_touching) against the scalar minimum image
// and JkrNormalLaw::forms pair by pair: the same decision to the last bit, also for distances
// within a few ulps of 2r1 and for pairs across the box faces, on one thread and on two.
TEST_CASE("contact detection through the lanes takes exactly the pairs the scalar minimum image says touch") {
  const double r1 = 1e-7, L = 12 * r1;
  JkrNormalLaw law;
  law.two_r1 = 2 * r1;
  const std::size_t n_pairs = 1003;  // not a multiple of the lane width: the scalar tail runs too
  Particles p;
  p.resize(2 * n_pairs);
  Rng rng(2026);
  const auto wrap = [L](double x) { return x - L * std::floor(x / L + 0.5); };
  std::vector<CandidatePair> pairs;
  for (std::size_t k = 0; k < n_pairs; ++k) {
    const Vec3 a{(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L};
    const Vec3 u = rng.unit_vector();
    // Two pairs in three at 2r1 to within ±4 ulps, the rest anywhere in [r1, 3r1].
    const double d = k % 3 != 0 ? 2 * r1 * (1 + (rng.uniform() * 8 - 4) * 0x1.0p-53) : r1 * (1 + 2 * rng.uniform());
    const Vec3 b = a + d * u;
    p.x[2 * k] = wrap(a.x); p.y[2 * k] = wrap(a.y); p.z[2 * k] = wrap(a.z);
    p.x[2 * k + 1] = wrap(b.x); p.y[2 * k + 1] = wrap(b.y); p.z[2 * k + 1] = wrap(b.z);
    const auto i = static_cast<std::int32_t>(2 * k);
    pairs.push_back({i, i + 1});
  }
  // A touching pair in the last full lane group and one in the scalar tail, whatever the seed.
  for (const std::size_t k : {n_pairs - n_pairs % lanes::Doubles::size() - 1, n_pairs - 1}) {
    const Vec3 a{p.x[2 * k], p.y[2 * k], p.z[2 * k]}, b = a + 2 * r1 * (1 - 1e-6) * Vec3{1, 0, 0};
    p.x[2 * k + 1] = wrap(b.x); p.y[2 * k + 1] = wrap(b.y); p.z[2 * k + 1] = wrap(b.z);
  }
  const Domain dom(PeriodicBox{L, 0.0, 1.0}, L, 64);  // a low threshold: the parallel loop runs
  std::vector<CandidatePair> want;
  std::size_t across = 0;
  for (const auto& pr : pairs) {
    const MinimumImage im = dom.image(p, pr.a, pr.b);
    if (law.forms(dot(im.r, im.r))) want.push_back(pr);
    across += dot(im.shift, im.shift) > 0 ? 1 : 0;
  }
  const auto taken = [&want](std::size_t k) {
    return std::any_of(want.begin(), want.end(), [k](const CandidatePair& pr) { return pr.a == static_cast<std::int32_t>(2 * k); });
  };
  REQUIRE(taken(n_pairs - n_pairs % lanes::Doubles::size() - 1));
  REQUIRE(taken(n_pairs - 1));
  REQUIRE(want.size() > 300);                 // the knife-edge pairs fall on both sides
  REQUIRE(want.size() < n_pairs - 300);
  REQUIRE(across > 50);
  const int threads_before = omp_get_max_threads();
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    VerletCandidates candidates(0.6 * r1, 2.6 * r1);
    candidates.restore(pairs, L, 0, 0);
    const auto got = candidates.take_touching(p, dom, law);
    REQUIRE(got.size() == want.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
      CHECK(got[k].a == want[k].a);
      CHECK(got[k].b == want[k].b);
    }
    CHECK(candidates.pairs().size() == n_pairs - want.size());
  }
  omp_set_num_threads(threads_before);
}
