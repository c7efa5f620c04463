// Setting the engine up: the law from the material, the initial state from an aggregate (with
// its validation), and the round trip through EngineState for checkpoints.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "aggregate/structure.hpp"
#include "engine/contact_lifecycle.hpp"
#include "engine/simulation.hpp"

namespace dustdem {

double stable_dt_limit_tc(const Material& m) {
  const double omega_max = 1.7 * std::sqrt(7.0 * m.k_s / m.m);  // MODEL §5
  return 2.0 / (omega_max * m.tc);
}

Simulation::Simulation(const SimulationConfig& config, const std::vector<Vec3>& positions, const std::vector<Bond>& bonds)
    : cfg_(config), mat_(config.material) {
  validate(positions, bonds);
  set_up_law();
  // MODEL §6.5 starts from touching bonds (x = 0): each relaxes to x = 1 and releases
  // U(0) − U(1) = 0.50 F_c δ0; the part that reaches the undamped tangential modes stays as
  // kinetic energy for ~10⁵ t_c. Shrinking every distance by 2r1/(2r1 − δ0) = c0 puts every
  // bond at x = 1 at once (pairs that come closer than 2r1 become contacts at the first step).
  std::vector<Vec3> start = positions;
  if (cfg_.bonds_at_equilibrium) {
    Vec3 centroid;
    for (const Vec3& x : positions) centroid += (1.0 / static_cast<double>(positions.size())) * x;
    for (Vec3& x : start) x = centroid + (1.0 / mat_.c0) * (x - centroid);
  }
  // MODEL §6.5: the box is centred on the aggregate's bounding box.
  const Vec3 centre = bounding_box_centre(start);
  const PeriodicBox box{cfg_.box_length > 0 ? cfg_.box_length : initial_box_length(start, mat_.r1), cfg_.cv, mat_.tc};
  dom_ = Domain(box, box.L0, cfg_.parallel_min);
  const double L = box.L0;
  p_.resize(start.size());
  for (std::size_t k = 0; k < start.size(); ++k) {
    const Vec3 x = cfg_.box_length > 0 ? start[k] : start[k] - centre;
    if (!(std::fabs(x.x) < L / 2 && std::fabs(x.y) < L / 2 && std::fabs(x.z) < L / 2))
      throw std::invalid_argument(fmt::format("particle {} at ({:.6g}, {:.6g}, {:.6g}) m lies outside the box of edge {:.6g} m",
                                              k, x.x, x.y, x.z, L));
    p_.x[k] = x.x; p_.y[k] = x.y; p_.z[k] = x.z;
  }
  for (const auto& b : bonds) create_contact(p_, c_, dom_, static_cast<std::int32_t>(b.i), static_cast<std::int32_t>(b.j));
  candidates_.rebuild(p_, c_, dom_, cfg_.resort_every != 0);
  refresh_forces();
}

void Simulation::set_up_law() {
  const double dt = cfg_.dt_tc * mat_.tc;
  law_.normal = {2 * mat_.r1, mat_.delta0, 1.0 / mat_.delta0, mat_.Fc, table_.get()};
  law_.damping = cfg_.kn * mat_.m / mat_.tc;  // MODEL §3
  law_.dt = dt;
  law_.springs = mat_.tangential_params();
  if (!cfg_.springs) law_.springs.k_r = law_.springs.k_s = law_.springs.k_t = 0;
  law_.inelastic = cfg_.inelastic;
  integrator_ = Integrator(dt, mat_.m, mat_.I, mat_.r1);
  const double skin = cfg_.skin_r1 * mat_.r1;
  candidates_ = VerletCandidates(skin, 2 * mat_.r1 + skin);
}

Simulation::Simulation(const SimulationConfig& config, EngineState st) : cfg_(config), mat_(config.material) {
  set_up_law();
  const std::size_t n = st.particles.size(), nc = st.contacts.size();
  for (const auto& f : kSlotOutputFields)
    if ((st.slot_outputs.*f.member).size() != nc)
      throw std::invalid_argument(
          fmt::format("state: slot output '{}' has {} entries for {} contacts", f.name, (st.slot_outputs.*f.member).size(), nc));
  for (std::size_t s = 0; s < nc; ++s)
    if (st.contacts.a[s] < 0 || st.contacts.b[s] < 0 || static_cast<std::size_t>(st.contacts.a[s]) >= n ||
        static_cast<std::size_t>(st.contacts.b[s]) >= n)
      throw std::invalid_argument(fmt::format("state: contact slot {} names particle {} / {} of {}", s, st.contacts.a[s], st.contacts.b[s], n));
  for (const auto& c : st.candidates)
    if (c.a < 0 || c.b < 0 || static_cast<std::size_t>(c.a) >= n || static_cast<std::size_t>(c.b) >= n)
      throw std::invalid_argument("state: a candidate pair names a particle that does not exist");
  dom_ = Domain({st.L0, cfg_.cv, mat_.tc}, st.L, cfg_.parallel_min);
  t_ = st.t;
  kinetic_ = st.kinetic;
  kinetic_peculiar_ = st.kinetic_peculiar;
  step_ = st.step;
  candidates_.restore(std::move(st.candidates), st.L_build, st.drift_bound, st.rebuilds);
  p_ = std::move(st.particles);
  c_ = std::move(st.contacts);
  c_.rehash();
  out_ = std::move(st.slot_outputs);
  out_.broken.assign(nc, 0);
  sums_ = st.sums;
  lost_ = st.lost;
}

EngineState Simulation::export_state() const {
  require_current_records("export_state");  // the state's slot_outputs hold the records
  EngineState st;
  st.L0 = dom_.box().L0; st.t = t_; st.L = dom_.length(); st.L_build = candidates_.L_build();
  st.drift_bound = candidates_.drift_bound(); st.kinetic = kinetic_; st.kinetic_peculiar = kinetic_peculiar_;
  st.step = step_; st.rebuilds = candidates_.rebuilds();
  st.sums = sums();
  st.lost = dissipation();
  if (dd_) {
    // The whole state by id, as one process would hold it after a re-sort. The candidate list
    // is rank-local: the state asks for a rebuild instead (drift bound = skin), which changes
    // no result (the rebuild schedule does not enter the trajectory).
    gather_whole(st.particles, st.contacts, st.slot_outputs);
    st.drift_bound = candidates_.cutoff() - 2 * mat_.r1;
    return st;
  }
  st.particles = p_;
  st.contacts = c_;
  st.slot_outputs = out_;
  st.candidates = candidates_.pairs();
  return st;
}

// Physical checks on the configuration and the aggregate, before any state is built.
void Simulation::validate(const std::vector<Vec3>& positions, const std::vector<Bond>& bonds) const {
  const Material& m = cfg_.material;
  const double limit = stable_dt_limit_tc(m);
  if (!(std::isfinite(cfg_.dt_tc) && cfg_.dt_tc > 0))
    throw std::invalid_argument(fmt::format("time step dt = {} t_c must be a positive number", cfg_.dt_tc));
  if (cfg_.dt_tc > limit)
    throw std::invalid_argument(fmt::format(
        "time step dt = {} t_c exceeds the stability limit {:.3f} t_c of the stiffest (sliding-rotation) mode, "
        "2/omega_max with omega_max = 1.7 sqrt(7 k_s/m) (MODEL §5)", cfg_.dt_tc, limit));
  if (!(std::isfinite(cfg_.kn) && cfg_.kn >= 0)) throw std::invalid_argument(fmt::format("damping k_n = {} must be >= 0", cfg_.kn));
  if (!(std::isfinite(cfg_.cv) && cfg_.cv >= 0)) throw std::invalid_argument(fmt::format("compression rate C_v = {} must be >= 0", cfg_.cv));
  if (!(cfg_.skin_r1 > 0 && cfg_.skin_r1 < 2)) throw std::invalid_argument(fmt::format("skin = {} r1 must lie in (0, 2)", cfg_.skin_r1));
  if (positions.empty()) throw std::invalid_argument("the aggregate has no particles");
  for (std::size_t k = 0; k < positions.size(); ++k)
    if (!std::isfinite(positions[k].x) || !std::isfinite(positions[k].y) || !std::isfinite(positions[k].z))
      throw std::invalid_argument(fmt::format("position of particle {} is not finite", k));
  if (positions.size() > 1 && bonds.empty()) throw std::invalid_argument("the aggregate has no bonds");
  // Pair vectors: minimum image when the box is given, open space otherwise (the §6.5 box
  // does not yet let the aggregate meet its images).
  const double L_given = cfg_.box_length;
  const auto separation = [&](std::int64_t i, std::int64_t j) {
    const Vec3 r = positions[i] - positions[j];
    return norm(L_given > 0 ? minimum_image(r, L_given, 1.0 / L_given).r : r);
  };
  // Overlap deeper than any contact can hold: d < 2r1 − 2δ0, found with the cell search.
  const double deep = 2 * m.r1 - 2 * m.delta0;
  Particles probe;
  probe.resize(positions.size());
  double extent = 0;
  for (const auto& x : positions) extent = std::max({extent, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
  const bool use_given_box = L_given > 0 && L_given >= 3 * deep && extent < L_given / 2;
  const double L = use_given_box ? L_given : std::max(4 * extent + 10 * m.r1, 3 * deep);
  for (std::size_t k = 0; k < positions.size(); ++k) { probe.x[k] = positions[k].x; probe.y[k] = positions[k].y; probe.z[k] = positions[k].z; }
  NeighbourSearch search;
  for (const auto& pr : search.candidate_pairs(probe, L, std::max(deep, L / (1 << 20) * 1.0001)))
    if (separation(pr.a, pr.b) < deep)
      throw std::invalid_argument(fmt::format("particles {} and {} overlap: d = {:.9g} r1 < 2 - 2 delta0/r1 = {:.9g}", pr.a, pr.b,
                                              separation(pr.a, pr.b) / m.r1, deep / m.r1));
  const auto n = static_cast<std::int64_t>(positions.size());
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const auto& b = bonds[k];
    if (b.i < 0 || b.j < 0 || b.i >= n || b.j >= n || b.i == b.j)
      throw std::invalid_argument(fmt::format("bond {} = ({}, {}) does not name two particles", k, b.i, b.j));
    const double d = separation(b.i, b.j);
    if (d > 2 * m.r1 + m.delta_c)
      throw std::invalid_argument(fmt::format("bond {} = ({}, {}) is not touching: d = {:.9g} r1 > 2 + delta_c/r1 = {:.9g}", k, b.i,
                                              b.j, d / m.r1, 2 + m.delta_c / m.r1));
  }
}

}  // namespace dustdem
