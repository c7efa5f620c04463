#include "run/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "aggregate/structure.hpp"
#include "quaternion.hpp"

namespace dustdem {

namespace {

// Fixed-size blocks for deterministic reductions: each block is summed in order by one
// thread, then the blocks in order, so sums do not depend on the thread count.
constexpr std::int64_t kBlock = 256;

Vec3 load(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z, std::size_t k) {
  return {x[k], y[k], z[k]};
}
void store(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z, std::size_t k, Vec3 v) {
  x[k] = v.x; y[k] = v.y; z[k] = v.z;
}

}  // namespace

double stable_dt_limit_tc(const Material& m) {
  const double omega_max = 1.7 * std::sqrt(7.0 * m.k_s / m.m);  // PHYSICS §5
  return 2.0 / (omega_max * m.tc);
}

Quat Simulation::orientation(std::int32_t k) const { return {p_.qw[k], p_.qx[k], p_.qy[k], p_.qz[k]}; }

Vec3 Simulation::separation(std::int32_t a, std::int32_t b) const {
  // PHYSICS §6.4: r_ab = x_a − x_b − L s_ab, s_ab = round((x_a − x_b)/L).
  const double inv_L = 1.0 / L_;
  const Vec3 r = load(p_.x, p_.y, p_.z, a) - load(p_.x, p_.y, p_.z, b);
  return r - L_ * Vec3{image_shift(r.x, inv_L), image_shift(r.y, inv_L), image_shift(r.z, inv_L)};
}

Simulation::SlotGeometry Simulation::slot_geometry(std::size_t k) const {
  const std::int32_t a = c_.a[k], b = c_.b[k];
  return {separation(a, b), rotate_vector(orientation(a), load(c_.bax, c_.bay, c_.baz, k)),
          rotate_vector(orientation(b), load(c_.bbx, c_.bby, c_.bbz, k))};
}

Simulation::Simulation(const SimulationConfig& config, const std::vector<Vec3>& positions, const std::vector<Bond>& bonds)
    : cfg_(config), mat_(config.material) {
  validate(positions, bonds);
  set_up_law();
  // PHYSICS §6.5 starts from touching bonds (x = 0): each relaxes to x = 1 and releases
  // U(0) − U(1) = 0.50 F_c δ0; the part that reaches the undamped tangential modes stays as
  // kinetic energy for ~10⁵ t_c. Shrinking every distance by 2r1/(2r1 − δ0) = c0 puts every
  // bond at x = 1 at once (pairs that come closer than 2r1 become contacts at the first step).
  std::vector<Vec3> start = positions;
  if (cfg_.bonds_at_equilibrium) {
    Vec3 centroid;
    for (const Vec3& x : positions) centroid += (1.0 / static_cast<double>(positions.size())) * x;
    for (Vec3& x : start) x = centroid + (1.0 / mat_.c0) * (x - centroid);
  }
  // PHYSICS §6.5: the box is centred on the aggregate's bounding box.
  const Vec3 centre = bounding_box_centre(start);
  box_ = {cfg_.box_length > 0 ? cfg_.box_length : initial_box_length(start, mat_.r1), cfg_.cv, mat_.tc};
  L_ = box_.L0;
  p_.resize(start.size());
  for (std::size_t k = 0; k < start.size(); ++k) {
    const Vec3 x = cfg_.box_length > 0 ? start[k] : start[k] - centre;
    if (!(std::fabs(x.x) < L_ / 2 && std::fabs(x.y) < L_ / 2 && std::fabs(x.z) < L_ / 2))
      throw std::invalid_argument(fmt::format("particle {} at ({:.6g}, {:.6g}, {:.6g}) m lies outside the box of edge {:.6g} m",
                                              k, x.x, x.y, x.z, L_));
    store(p_.x, p_.y, p_.z, k, x);
  }
  for (const auto& b : bonds) create_contact(static_cast<std::int32_t>(b.i), static_cast<std::int32_t>(b.j));
  rebuild(cfg_.resort_every != 0);
  compute_forces(false);
  omega2_max_ = max_omega2();
}

void Simulation::set_up_law() {
  dt_ = cfg_.dt_tc * mat_.tc;
  law_.two_r1 = 2 * mat_.r1;
  law_.inv_delta0 = 1.0 / mat_.delta0;
  law_.Fc = mat_.Fc;
  law_.damping = cfg_.kn * mat_.m / mat_.tc;  // PHYSICS §3
  law_.dt = dt_;
  law_.springs = mat_.tangential_params();
  if (!cfg_.springs) law_.springs.k_r = law_.springs.k_s = law_.springs.k_t = 0;
  law_.inelastic = cfg_.inelastic;
  law_.table = table_.get();
  skin_ = cfg_.skin_r1 * mat_.r1;
  cutoff_ = 2 * mat_.r1 + skin_;
}

std::vector<std::vector<double>*> Simulation::slot_outputs() {
  return {&out_fx_, &out_fy_, &out_fz_, &out_tax_, &out_tay_, &out_taz_, &out_tbx_, &out_tby_, &out_tbz_,
          &out_d_, &out_x_, &out_fn_, &out_fd_};
}

Simulation::Simulation(const SimulationConfig& config, EngineState st) : cfg_(config), mat_(config.material) {
  set_up_law();
  const std::size_t n = st.particles.size(), nc = st.contacts.size();
  for (int k = 0; k < EngineState::kSlotOutputs; ++k)
    if (st.slot_outputs[k].size() != nc)
      throw std::invalid_argument(fmt::format("state: slot output '{}' has {} entries for {} contacts",
                                              EngineState::kSlotOutputNames[k], st.slot_outputs[k].size(), nc));
  for (std::size_t s = 0; s < nc; ++s)
    if (st.contacts.a[s] < 0 || st.contacts.b[s] < 0 || static_cast<std::size_t>(st.contacts.a[s]) >= n ||
        static_cast<std::size_t>(st.contacts.b[s]) >= n)
      throw std::invalid_argument(fmt::format("state: contact slot {} names particle {} / {} of {}", s, st.contacts.a[s], st.contacts.b[s], n));
  for (const auto& c : st.candidates)
    if (c.a < 0 || c.b < 0 || static_cast<std::size_t>(c.a) >= n || static_cast<std::size_t>(c.b) >= n)
      throw std::invalid_argument("state: a candidate pair names a particle that does not exist");
  box_ = {st.L0, cfg_.cv, mat_.tc};
  t_ = st.t; L_ = st.L; L_build_ = st.L_build; drift_bound_ = st.drift_bound; kinetic_ = st.kinetic;
  kinetic_peculiar_ = st.kinetic_peculiar;
  step_ = st.step; rebuilds_ = st.rebuilds;
  p_ = std::move(st.particles);
  c_ = std::move(st.contacts);
  c_.rehash();
  auto outs = slot_outputs();
  for (int k = 0; k < EngineState::kSlotOutputs; ++k) *outs[k] = std::move(st.slot_outputs[k]);
  out_broken_.assign(nc, 0);
  candidates_ = std::move(st.candidates);
  sums_ = st.sums;
  lost_ = st.lost;
  gather_stale_ = true;
  omega2_max_ = max_omega2();
  for (std::size_t k = 0; k < p_.size(); ++k)
    torque2_max_ = std::max(torque2_max_, p_.tx[k] * p_.tx[k] + p_.ty[k] * p_.ty[k] + p_.tz[k] * p_.tz[k]);
}

EngineState Simulation::export_state() const {
  EngineState st;
  st.L0 = box_.L0; st.t = t_; st.L = L_; st.L_build = L_build_; st.drift_bound = drift_bound_; st.kinetic = kinetic_;
  st.kinetic_peculiar = kinetic_peculiar_;
  st.step = step_; st.rebuilds = rebuilds_;
  st.particles = p_;
  st.contacts = c_;
  const std::vector<double>* outs[] = {&out_fx_, &out_fy_, &out_fz_, &out_tax_, &out_tay_, &out_taz_, &out_tbx_,
                                       &out_tby_, &out_tbz_, &out_d_, &out_x_, &out_fn_, &out_fd_};
  for (int k = 0; k < EngineState::kSlotOutputs; ++k) st.slot_outputs[k] = *outs[k];
  st.candidates = candidates_;
  st.sums = sums_;
  st.lost = lost_;
  return st;
}

void Simulation::validate(const std::vector<Vec3>& positions, const std::vector<Bond>& bonds) const {
  const Material& m = cfg_.material;
  const double limit = stable_dt_limit_tc(m);
  if (!(std::isfinite(cfg_.dt_tc) && cfg_.dt_tc > 0))
    throw std::invalid_argument(fmt::format("time step dt = {} t_c must be a positive number", cfg_.dt_tc));
  if (cfg_.dt_tc > limit)
    throw std::invalid_argument(fmt::format(
        "time step dt = {} t_c exceeds the stability limit {:.3f} t_c of the stiffest (sliding-rotation) mode, "
        "2/omega_max with omega_max = 1.7 sqrt(7 k_s/m) (PHYSICS 5)", cfg_.dt_tc, limit));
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
    Vec3 r = positions[i] - positions[j];
    if (L_given > 0) r = r - L_given * Vec3{std::round(r.x / L_given), std::round(r.y / L_given), std::round(r.z / L_given)};
    return norm(r);
  };
  // Overlap deeper than any contact can hold: d < 2r1 − 2δ0, found with the cell search.
  const double deep = 2 * m.r1 - 2 * m.delta0;
  Particles probe;
  probe.resize(positions.size());
  double extent = 0;
  for (const auto& x : positions) extent = std::max({extent, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
  const bool use_given_box = L_given > 0 && L_given >= 3 * deep && extent < L_given / 2;
  const double L = use_given_box ? L_given : std::max(4 * extent + 10 * m.r1, 3 * deep);
  for (std::size_t k = 0; k < positions.size(); ++k) store(probe.x, probe.y, probe.z, k, positions[k]);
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

double Simulation::filling_factor() const {
  return 4.0 * std::numbers::pi * mat_.r1 * mat_.r1 * mat_.r1 * static_cast<double>(p_.size()) / (3.0 * L_ * L_ * L_);
}

double Simulation::create_contact(std::int32_t ia, std::int32_t ib) {
  if (p_.id[ia] > p_.id[ib]) std::swap(ia, ib);  // slot end a holds the smaller id
  const Vec3 r = separation(ia, ib);
  const Vec3 n_c = normalized(r);
  // PHYSICS §4.1: n_a = −n_c, n_b = +n_c, frozen in the body frames; φ = 0; n_prev = n_c.
  c_.insert(pair_key(p_.id[ia], p_.id[ib]), ia, ib, rotate_vector_inverse(orientation(ia), -n_c),
            rotate_vector_inverse(orientation(ib), n_c), 0.0, n_c);
  gather_stale_ = true;
  return (2 * mat_.r1 - norm(r)) / mat_.delta0;
}

void Simulation::rebuild(bool resort) {
  if (resort) {
    const auto order = search_.morton_order(p_, L_, cutoff_);
    p_.permute(order);
    std::vector<std::int64_t> new_index(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) new_index[order[k]] = static_cast<std::int64_t>(k);
    c_.remap_particles(new_index);
    // Slots follow the particles (both ends near in memory), in a deterministic order.
    std::vector<std::int64_t> slots(c_.size());
    for (std::size_t s = 0; s < slots.size(); ++s) slots[s] = static_cast<std::int64_t>(s);
    std::sort(slots.begin(), slots.end(), [&](std::int64_t u, std::int64_t v) {
      const auto ku = std::minmax(c_.a[u], c_.b[u]), kv = std::minmax(c_.a[v], c_.b[v]);
      return ku < kv;
    });
    c_.reorder_slots(slots);
    gather_stale_ = true;
  }
  auto pairs = search_.candidate_pairs(p_, L_, cutoff_);
  candidates_.clear();
  for (const auto& pr : pairs)
    if (c_.find(pair_key(p_.id[pr.a], p_.id[pr.b])) < 0) candidates_.push_back(pr);
  L_build_ = L_;
  drift_bound_ = 0;
  ++rebuilds_;
}

void Simulation::maybe_rebuild(bool force_resort) {
  // A pair can approach by at most 2 × (largest displacement) + √3 ΔL (image motion).
  const bool stale = 2 * drift_bound_ + std::sqrt(3.0) * (L_build_ - L_) > skin_;
  if (force_resort) rebuild(true);
  else if (stale) rebuild(cfg_.resort_every < 0);
}

Simulation::KickSums Simulation::kick() {
  const double hm = 0.5 * dt_ / mat_.m, hi = 0.5 * dt_ / mat_.I;
  const auto n = static_cast<std::int64_t>(p_.size());
  const std::int64_t blocks = (n + kBlock - 1) / kBlock;
  kick_blocks_.resize(static_cast<std::size_t>(blocks));
  double* __restrict vx = p_.vx.data();
  double* __restrict vy = p_.vy.data();
  double* __restrict vz = p_.vz.data();
  double* __restrict wx = p_.wx.data();
  double* __restrict wy = p_.wy.data();
  double* __restrict wz = p_.wz.data();
  const double* __restrict fx = p_.fx.data();
  const double* __restrict fy = p_.fy.data();
  const double* __restrict fz = p_.fz.data();
  const double* __restrict tx = p_.tx.data();
  const double* __restrict ty = p_.ty.data();
  const double* __restrict tz = p_.tz.data();
  const double* __restrict px = p_.x.data();
  const double* __restrict py = p_.y.data();
  const double* __restrict pz = p_.z.data();
  // Fixed blocks: the sums (kinetic energies) do not depend on the thread count.
#pragma omp parallel for schedule(static) if (blocks > cfg_.parallel_min / kBlock)
  for (std::int64_t blk = 0; blk < blocks; ++blk) {
    double vvx = 0, vvy = 0, vvz = 0, xvx = 0, xvy = 0, xvz = 0, xxx = 0, xxy = 0, xxz = 0;
    double svx = 0, svy = 0, svz = 0, sx = 0, sy = 0, sz = 0, w2max = 0;
    const std::int64_t end = std::min(n, (blk + 1) * kBlock);
#pragma omp simd reduction(+ : vvx, vvy, vvz, xvx, xvy, xvz, xxx, xxy, xxz, svx, svy, svz, sx, sy, sz) reduction(max : w2max)
    for (std::int64_t k = blk * kBlock; k < end; ++k) {
      vx[k] += hm * fx[k]; vy[k] += hm * fy[k]; vz[k] += hm * fz[k];
      wx[k] += hi * tx[k]; wy[k] += hi * ty[k]; wz[k] += hi * tz[k];
      vvx += vx[k] * vx[k]; vvy += vy[k] * vy[k]; vvz += vz[k] * vz[k];
      xvx += px[k] * vx[k]; xvy += py[k] * vy[k]; xvz += pz[k] * vz[k];
      xxx += px[k] * px[k]; xxy += py[k] * py[k]; xxz += pz[k] * pz[k];
      svx += vx[k]; svy += vy[k]; svz += vz[k];
      sx += px[k]; sy += py[k]; sz += pz[k];
      const double w2 = wx[k] * wx[k] + wy[k] * wy[k] + wz[k] * wz[k];
      w2max = w2 > w2max ? w2 : w2max;
    }
    kick_blocks_[static_cast<std::size_t>(blk)] = {
        {vvx, vvy, vvz}, {xvx, xvy, xvz}, {xxx, xxy, xxz}, {svx, svy, svz}, {sx, sy, sz}, w2max};
  }
  KickSums out;
  for (const KickSums& b : kick_blocks_) {
    out.vv += b.vv;
    out.xv += b.xv;
    out.xx += b.xx;
    out.v += b.v;
    out.x += b.x;
    out.w2max = std::max(out.w2max, b.w2max);
  }
  return out;
}

double Simulation::peculiar_v2(const KickSums& s) const {
  // PHYSICS §7 (correction): the kinetic pressure is carried by the velocities relative to the
  // mean flow. In the shrinking box that flow is linear, u_c(x) = α_c x_c + β_c per axis: α = L̇/L
  // once the network deforms with the box, ≈ 0 while an unpercolated aggregate ignores it. So
  // the flow is the least-squares fit of v_c on x_c, and Σ|w|² the residual of that fit:
  // Σ_c [S_vv − N v̄² − (S_xv − N x̄ v̄)²/(S_xx − N x̄²)]. It removes 6 of 3N degrees of freedom.
  const double n = static_cast<double>(p_.size());
  double total = 0;
  const double vv[3] = {s.vv.x, s.vv.y, s.vv.z}, xv[3] = {s.xv.x, s.xv.y, s.xv.z}, xx[3] = {s.xx.x, s.xx.y, s.xx.z};
  const double sv[3] = {s.v.x, s.v.y, s.v.z}, sx[3] = {s.x.x, s.x.y, s.x.z};
  for (int c = 0; c < 3; ++c) {
    const double var_v = vv[c] - sv[c] * sv[c] / n, cov = xv[c] - sx[c] * sv[c] / n, var_x = xx[c] - sx[c] * sx[c] / n;
    total += var_v - (var_x > 0 ? cov * cov / var_x : 0.0);
  }
  return std::max(total, 0.0);
}

double Simulation::max_omega2() const {
  double w2max = 0;
  for (std::size_t k = 0; k < p_.size(); ++k)
    w2max = std::max(w2max, p_.wx[k] * p_.wx[k] + p_.wy[k] * p_.wy[k] + p_.wz[k] * p_.wz[k]);
  return w2max;
}

void Simulation::kick_and_drift() {
  const auto n = static_cast<std::int64_t>(p_.size());
  const double dt = dt_, hm = 0.5 * dt_ / mat_.m, hi = 0.5 * dt_ / mat_.I;
  // PHYSICS §6.1: the closed form at t^{n+1}. §6.3: a particle leaving through a face
  // re-enters as its image, velocity converted. It moves < r1 per step (checked below), so
  // one shift per axis suffices; written branch-free so the loop vectorizes.
  const double L_new = box_.length(t_ + dt), half = 0.5 * L_new, Ldot = box_.rate(t_ + dt);
  const auto wrap = [L_new, half, Ldot](double& x, double& v) {
    const double shift = (x < -half ? 1.0 : 0.0) - (x >= half ? 1.0 : 0.0);
    x += shift * L_new;
    v += shift * Ldot;
  };
  // Local restrict pointers: without them GCC assumes the arrays alias and will not vectorize.
  double* __restrict x = p_.x.data();
  double* __restrict y = p_.y.data();
  double* __restrict z = p_.z.data();
  double* __restrict vx = p_.vx.data();
  double* __restrict vy = p_.vy.data();
  double* __restrict vz = p_.vz.data();
  double* __restrict wx = p_.wx.data();
  double* __restrict wy = p_.wy.data();
  double* __restrict wz = p_.wz.data();
  double* __restrict qw = p_.qw.data();
  double* __restrict qx = p_.qx.data();
  double* __restrict qy = p_.qy.data();
  double* __restrict qz = p_.qz.data();
  const double* __restrict fx = p_.fx.data();
  const double* __restrict fy = p_.fy.data();
  const double* __restrict fz = p_.fz.data();
  const double* __restrict tx = p_.tx.data();
  const double* __restrict ty = p_.ty.data();
  const double* __restrict tz = p_.tz.data();
  // PHYSICS §4.2 orientations: the branch-free small-angle step when no particle can turn by
  // 0.2 rad or more in this step, bounded by |ω^{n+1/2}| ≤ max|ω^n| + Δt max|T|/(2I); the exact
  // step otherwise. Both give identical results for small angles, so the choice (a bound, made
  // before the loop so the loop has one path) changes only the speed.
  const double w_bound = std::sqrt(omega2_max_) + hi * std::sqrt(torque2_max_);
  const bool small = is_small_rotation(w_bound * w_bound, dt);
  double v2max = 0, finite_probe = 0;
#pragma omp parallel for simd schedule(static) reduction(max : v2max) reduction(+ : finite_probe) if (n > cfg_.parallel_min)
  for (std::int64_t k = 0; k < n; ++k) {
    vx[k] += hm * fx[k]; vy[k] += hm * fy[k]; vz[k] += hm * fz[k];  // PHYSICS §5 step 1
    wx[k] += hi * tx[k]; wy[k] += hi * ty[k]; wz[k] += hi * tz[k];
    const double v2 = vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k];
    v2max = v2 > v2max ? v2 : v2max;
    finite_probe += v2 + wx[k] + wy[k] + wz[k];  // NaN or inf anywhere survives the sum
    x[k] += dt * vx[k]; y[k] += dt * vy[k]; z[k] += dt * vz[k];  // step 2
    wrap(x[k], vx[k]);                                             // step 3
    wrap(y[k], vy[k]);
    wrap(z[k], vz[k]);
    const Quat q0{qw[k], qx[k], qy[k], qz[k]};
    const Quat q = small ? rotate_small(q0, {wx[k], wy[k], wz[k]}, dt) : q0;
    qw[k] = q.w; qx[k] = q.x; qy[k] = q.y; qz[k] = q.z;
  }
  if (!small) {
#pragma omp parallel for schedule(static) if (n > cfg_.parallel_min)
    for (std::int64_t k = 0; k < n; ++k) {
      const Quat q = rotate_by({qw[k], qx[k], qy[k], qz[k]}, {wx[k], wy[k], wz[k]}, dt);
      qw[k] = q.w; qx[k] = q.x; qy[k] = q.y; qz[k] = q.z;
    }
  }
  if (!(v2max * dt * dt <= mat_.r1 * mat_.r1) || !std::isfinite(finite_probe)) {
    for (std::int64_t k = 0; k < n; ++k) {
      const double v2 = p_.vx[k] * p_.vx[k] + p_.vy[k] * p_.vy[k] + p_.vz[k] * p_.vz[k];
      if (!(v2 * dt * dt <= mat_.r1 * mat_.r1) || !std::isfinite(v2 + p_.wx[k] + p_.wy[k] + p_.wz[k]))
        throw std::runtime_error(fmt::format("blow-up at step {}: particle id {} has |v| dt = {:.3g} r1 (limit 1 r1) "
                                             "or a non-finite state", step_ + 1, p_.id[k], std::sqrt(v2) * dt / mat_.r1));
    }
  }
  drift_bound_ += std::sqrt(v2max) * dt;
  t_ += dt;
  L_ = L_new;
}

void Simulation::detect_new_contacts() {
  const auto m = static_cast<std::int64_t>(candidates_.size());
  const double inv_L = 1.0 / L_, L = L_, touch2 = 4 * mat_.r1 * mat_.r1;
  std::vector<std::vector<std::int64_t>> found(static_cast<std::size_t>(omp_get_max_threads()));
#pragma omp parallel if (m > cfg_.parallel_min)
  {
    auto& mine = found[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < m; ++k) {
      const auto [a, b] = candidates_[k];
      double rx = p_.x[a] - p_.x[b], ry = p_.y[a] - p_.y[b], rz = p_.z[a] - p_.z[b];
      rx -= L * image_shift(rx, inv_L);
      ry -= L * image_shift(ry, inv_L);
      rz -= L * image_shift(rz, inv_L);
      if (rx * rx + ry * ry + rz * rz <= touch2) mine.push_back(k);  // PHYSICS §2: forms at d ≤ 2r1
    }
  }
  std::vector<std::int64_t> formed;
  for (auto& v : found) formed.insert(formed.end(), v.begin(), v.end());
  if (formed.empty()) return;
  std::sort(formed.begin(), formed.end());
  for (auto k : formed) {
    const auto [a, b] = candidates_[k];
    const double x = create_contact(a, b);
    // Snap-in: the potential jumps from 0 to U_N(x) (PHYSICS §2, §10.7 ledger).
    lost_.snap_in -= jkr::potential_of_y(table_->y(x)) * mat_.Fc * mat_.delta0;
  }
  for (auto it = formed.rbegin(); it != formed.rend(); ++it) {
    candidates_[*it] = candidates_.back();
    candidates_.pop_back();
  }
}

void Simulation::compute_forces(bool advance_state) {
  // The initial evaluation (t = 0, or after a test sets velocities) must not advance φ.
  ContactLaw law = law_;
  if (!advance_state) law.dt = 0;
  {
    auto timer = timers_.time(Phase::Forces);
    const std::size_t nc = c_.size();
    for (auto* v : {&out_fx_, &out_fy_, &out_fz_, &out_tax_, &out_tay_, &out_taz_, &out_tbx_, &out_tby_, &out_tbz_, &out_d_,
                    &out_x_, &out_fn_, &out_fd_})
      v->resize(nc);
    out_broken_.assign(nc, 0);
    const std::int64_t blocks = (static_cast<std::int64_t>(nc) + kBlock - 1) / kBlock;
    struct BlockSums {
      double vir_jkr = 0, vir_damp = 0, f_jkr = 0, f_pos = 0, roll = 0, slide = 0, twist = 0, damp = 0;
      std::int64_t n_pos = 0, broken = 0;
    };
    std::vector<BlockSums> bs(static_cast<std::size_t>(blocks));
    const double inv_L = 1.0 / L_, L = L_, Ldot = box_.rate(t_);
    const double inv_damp = law_.damping > 0 ? 1.0 / law_.damping : 0.0;
#pragma omp parallel for schedule(static) if (blocks > cfg_.parallel_min / kBlock)
    for (std::int64_t blk = 0; blk < blocks; ++blk) {
      BlockSums s;
      const std::int64_t end = std::min<std::int64_t>(static_cast<std::int64_t>(nc), (blk + 1) * kBlock);
      for (std::int64_t k = blk * kBlock; k < end; ++k) {
        const std::int32_t a = c_.a[k], b = c_.b[k];
        Vec3 r{p_.x[a] - p_.x[b], p_.y[a] - p_.y[b], p_.z[a] - p_.z[b]};
        const Vec3 shift{image_shift(r.x, inv_L), image_shift(r.y, inv_L), image_shift(r.z, inv_L)};
        r = r - L * shift;
        ContactInput in{r,
                        Vec3{p_.vx[a] - p_.vx[b], p_.vy[a] - p_.vy[b], p_.vz[a] - p_.vz[b]} - Ldot * shift,  // PHYSICS §6.4
                        {p_.wx[a], p_.wy[a], p_.wz[a]},
                        {p_.wx[b], p_.wy[b], p_.wz[b]},
                        orientation(a),
                        orientation(b)};
        ContactState st{load(c_.bax, c_.bay, c_.baz, k), load(c_.bbx, c_.bby, c_.bbz, k), c_.phi[k], load(c_.npx, c_.npy, c_.npz, k)};
        const ContactOutput o = evaluate_contact(law, in, st);
        out_d_[k] = o.d;
        out_x_[k] = o.x;
        if (o.broken) {
          out_broken_[k] = 1;
          ++s.broken;
          out_fn_[k] = out_fd_[k] = 0;
          store(out_fx_, out_fy_, out_fz_, k, {});
          store(out_tax_, out_tay_, out_taz_, k, {});
          store(out_tbx_, out_tby_, out_tbz_, k, {});
          continue;
        }
        if (o.lost.pointers_moved) {  // rare: write the corrected pointers back
          store(c_.bax, c_.bay, c_.baz, k, st.body_a);
          store(c_.bbx, c_.bby, c_.bbz, k, st.body_b);
        }
        c_.phi[k] = st.phi;
        store(c_.npx, c_.npy, c_.npz, k, st.n_prev);
        out_fn_[k] = o.F_jkr;
        out_fd_[k] = o.F_damp;
        store(out_fx_, out_fy_, out_fz_, k, o.force_a);
        store(out_tax_, out_tay_, out_taz_, k, o.torque_a);
        store(out_tbx_, out_tby_, out_tbz_, k, o.torque_b);
        s.vir_jkr += o.d * o.F_jkr;
        s.vir_damp += o.d * o.F_damp;
        s.f_jkr += o.F_jkr;
        if (o.x > 0) { s.f_pos += o.F_jkr; ++s.n_pos; }
        s.roll += o.lost.roll;
        s.slide += o.lost.slide;
        s.twist += o.lost.twist;
        s.damp += o.F_damp * o.F_damp * inv_damp * dt_;  // c v_n² Δt
      }
      bs[blk] = s;
    }
    sums_ = {};
    std::int64_t broken = 0;
    for (const auto& s : bs) {
      sums_.virial_jkr += s.vir_jkr;
      sums_.virial_damp += s.vir_damp;
      sums_.force_jkr += s.f_jkr;
      sums_.force_positive += s.f_pos;
      sums_.n_positive += s.n_pos;
      lost_.roll += s.roll;
      lost_.slide += s.slide;
      lost_.twist += s.twist;
      lost_.damp += s.damp;
      broken += s.broken;
    }
    if (broken > 0) remove_broken_contacts();
  }
  auto timer = timers_.time(Phase::Gather);
  if (gather_stale_) build_gather_index();
  const auto n = static_cast<std::int64_t>(p_.size());
  double t2max = 0;
#pragma omp parallel for schedule(static) reduction(max : t2max) if (n > cfg_.parallel_min)
  for (std::int64_t k = 0; k < n; ++k) {
    Vec3 f, t;
    for (std::int64_t e = gather_start_[k]; e < gather_start_[k + 1]; ++e) {
      const std::int64_t s = gather_[e] >> 1;
      if (gather_[e] & 1) {  // side b
        f -= load(out_fx_, out_fy_, out_fz_, s);
        t += load(out_tbx_, out_tby_, out_tbz_, s);
      } else {
        f += load(out_fx_, out_fy_, out_fz_, s);
        t += load(out_tax_, out_tay_, out_taz_, s);
      }
    }
    store(p_.fx, p_.fy, p_.fz, k, f);
    store(p_.tx, p_.ty, p_.tz, k, t);
    t2max = std::max(t2max, dot(t, t));
  }
  torque2_max_ = t2max;
}

void Simulation::remove_broken_contacts() {
  const auto sp = law_.springs;
  for (std::int64_t k = static_cast<std::int64_t>(c_.size()) - 1; k >= 0; --k) {
    if (!out_broken_[k]) continue;
    const std::int32_t a = c_.a[k], b = c_.b[k];
    // PHYSICS §2: U_N(x_break) and the spring energies are dissipated with the contact.
    const SlotGeometry g = slot_geometry(static_cast<std::size_t>(k));
    const Vec3 n_a = g.n_a, n_b = g.n_b, n_c = normalized(g.r);
    lost_.breaking += jkr::potential_of_y(jkr::y_break) * mat_.Fc * mat_.delta0 +
                      tangential::rolling_energy(sp, tangential::rolling_displacement(sp, n_a, n_b)) +
                      tangential::sliding_energy(sp, tangential::sliding_displacement(sp, n_a, n_b, n_c)) +
                      tangential::twisting_energy(sp, c_.phi[k]);
    candidates_.push_back({a, b});
    c_.erase(static_cast<std::size_t>(k));
    const std::size_t last = out_fx_.size() - 1;
    for (auto* v : {&out_fx_, &out_fy_, &out_fz_, &out_tax_, &out_tay_, &out_taz_, &out_tbx_, &out_tby_, &out_tbz_, &out_d_,
                    &out_x_, &out_fn_, &out_fd_}) {
      (*v)[k] = (*v)[last];
      v->pop_back();
    }
    out_broken_[k] = out_broken_[last];
    out_broken_.pop_back();
  }
  gather_stale_ = true;
}

void Simulation::build_gather_index() {
  const std::size_t n = p_.size(), nc = c_.size();
  gather_start_.assign(n + 1, 0);
  for (std::size_t s = 0; s < nc; ++s) { ++gather_start_[c_.a[s] + 1]; ++gather_start_[c_.b[s] + 1]; }
  for (std::size_t k = 0; k < n; ++k) gather_start_[k + 1] += gather_start_[k];
  gather_.resize(2 * nc);
  std::vector<std::int64_t> fill(gather_start_.begin(), gather_start_.end() - 1);
  for (std::size_t s = 0; s < nc; ++s) {  // slot order within each particle: fixed summation order
    gather_[fill[c_.a[s]]++] = static_cast<std::int64_t>(2 * s);
    gather_[fill[c_.b[s]]++] = static_cast<std::int64_t>(2 * s + 1);
  }
  gather_stale_ = false;
}

void Simulation::refresh_forces() {
  compute_forces(false);
  omega2_max_ = max_omega2();
}

void Simulation::step() {
  { auto t = timers_.time(Phase::Drift); kick_and_drift(); }      // PHYSICS §5 steps 1-3
  {
    auto t = timers_.time(Phase::Neighbours);
    maybe_rebuild(cfg_.resort_every > 0 && (step_ + 1) % cfg_.resort_every == 0);
  }
  { auto t = timers_.time(Phase::Contacts); detect_new_contacts(); }  // step 4 (breaking: in the kernel)
  compute_forces(true);                                           // steps 5-6
  {
    auto t = timers_.time(Phase::Kick);
    const KickSums sums = kick();                                 // step 7
    kinetic_ = 0.5 * mat_.m * (sums.vv.x + sums.vv.y + sums.vv.z);  // Σ ½ m v² at n+1
    kinetic_peculiar_ = 0.5 * mat_.m * peculiar_v2(sums);
    flow_virial_ = box_.rate(t_) / L_ * mat_.m * (sums.xv.x + sums.xv.y + sums.xv.z);
    omega2_max_ = sums.w2max;
  }
  ++step_;
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k) step();
}

Energies Simulation::energies() const {
  Energies e;
  const auto sp = law_.springs;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    e.kinetic += 0.5 * mat_.m * (p_.vx[k] * p_.vx[k] + p_.vy[k] * p_.vy[k] + p_.vz[k] * p_.vz[k]);
    e.rotational += 0.5 * mat_.I * (p_.wx[k] * p_.wx[k] + p_.wy[k] * p_.wy[k] + p_.wz[k] * p_.wz[k]);
  }
  for (std::size_t k = 0; k < c_.size(); ++k) {
    const SlotGeometry g = slot_geometry(k);
    const double d = norm(g.r);
    e.normal += jkr::potential_of_y(table_->y((2 * mat_.r1 - d) / mat_.delta0)) * mat_.Fc * mat_.delta0;
    e.roll += tangential::rolling_energy(sp, tangential::rolling_displacement(sp, g.n_a, g.n_b));
    e.slide += tangential::sliding_energy(sp, tangential::sliding_displacement(sp, g.n_a, g.n_b, (1.0 / d) * g.r));
    e.twist += tangential::twisting_energy(sp, c_.phi[k]);
  }
  return e;
}

std::vector<ContactRecord> Simulation::contact_records() const {
  std::vector<ContactRecord> out(c_.size());
  const auto sp = law_.springs;
  for (std::size_t k = 0; k < c_.size(); ++k) {
    const SlotGeometry g = slot_geometry(k);
    out[k] = {p_.id[c_.a[k]], p_.id[c_.b[k]], out_x_[k], out_fn_[k], out_fd_[k], out_d_[k], c_.phi[k],
              tangential::rolling_displacement(sp, g.n_a, g.n_b), tangential::sliding_displacement(sp, g.n_a, g.n_b, normalized(g.r))};
  }
  return out;
}

Vec3 Simulation::linear_momentum() const {
  Vec3 s;
  for (std::size_t k = 0; k < p_.size(); ++k) s += mat_.m * load(p_.vx, p_.vy, p_.vz, k);
  return s;
}

Vec3 Simulation::angular_momentum() const {
  Vec3 s;
  for (std::size_t k = 0; k < p_.size(); ++k)
    s += mat_.m * cross(load(p_.x, p_.y, p_.z, k), load(p_.vx, p_.vy, p_.vz, k)) + mat_.I * load(p_.wx, p_.wy, p_.wz, k);
  return s;
}

}  // namespace dustdem
