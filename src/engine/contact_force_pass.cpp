#include "engine/contact_force_pass.hpp"

#include <algorithm>

namespace dustdem {

namespace {

Vec3 load(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z, std::size_t k) {
  return {x[k], y[k], z[k]};
}
void store(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z, std::size_t k, Vec3 v) {
  x[k] = v.x; y[k] = v.y; z[k] = v.z;
}

}  // namespace

ForcePassSums& ForcePassSums::operator+=(const ForcePassSums& o) {
  virial_jkr += o.virial_jkr;
  virial_damp += o.virial_damp;
  force_jkr += o.force_jkr;
  force_positive += o.force_positive;
  n_positive += o.n_positive;
  roll += o.roll;
  slide += o.slide;
  twist += o.twist;
  damp += o.damp;
  broken += o.broken;
  return *this;
}

// The slot loop is one function on purpose: gathering the inputs, the kernel call and the
// stores stay in one place the compiler can see whole (it is the hottest loop of the code).
ForcePassSums evaluate_contacts(const ContactLaw& law, const Particles& p, ContactMap& c, const Domain& dom, double Ldot,
                                double damping_dt, std::size_t first_new, SlotOutputs& out, ForcePassSums init) {
  const std::size_t nc = c.size();
  out.resize(nc);
  ContactLaw fresh = law;  // the kernel's Δt serves only the twist increment
  fresh.dt = 0;
  const double inv_damp = law.damping > 0 ? 1.0 / law.damping : 0.0;
  return dom.sum_blocks(static_cast<std::int64_t>(nc), init, [&](std::int64_t begin, std::int64_t end) {
    ForcePassSums s;
    for (std::int64_t k = begin; k < end; ++k) {
      const std::int32_t a = c.a[k], b = c.b[k];
      const MinimumImage im = dom.image(p, a, b);
      ContactInput in{im.r,
                      Vec3{p.vx[a] - p.vx[b], p.vy[a] - p.vy[b], p.vz[a] - p.vz[b]} - Ldot * im.shift,  // PHYSICS §6.4
                      {p.wx[a], p.wy[a], p.wz[a]},
                      {p.wx[b], p.wy[b], p.wz[b]},
                      {p.qw[a], p.qx[a], p.qy[a], p.qz[a]},
                      {p.qw[b], p.qx[b], p.qy[b], p.qz[b]}};
      ContactState st{load(c.bax, c.bay, c.baz, k), load(c.bbx, c.bby, c.bbz, k), c.phi[k], load(c.npx, c.npy, c.npz, k)};
      const ContactOutput o = evaluate_contact(static_cast<std::size_t>(k) < first_new ? law : fresh, in, st);
      out.d[k] = o.d;
      out.x[k] = o.x;
      if (o.broken) {
        out.broken[k] = 1;
        ++s.broken;
        out.F_jkr[k] = out.F_damp[k] = 0;
        store(out.fx, out.fy, out.fz, k, {});
        store(out.tax, out.tay, out.taz, k, {});
        store(out.tbx, out.tby, out.tbz, k, {});
        continue;
      }
      if (o.lost.pointers_moved) {  // rare: write the corrected pointers back
        store(c.bax, c.bay, c.baz, k, st.body_a);
        store(c.bbx, c.bby, c.bbz, k, st.body_b);
      }
      c.phi[k] = st.phi;
      store(c.npx, c.npy, c.npz, k, st.n_prev);
      out.F_jkr[k] = o.F_jkr;
      out.F_damp[k] = o.F_damp;
      store(out.fx, out.fy, out.fz, k, o.force_a);
      store(out.tax, out.tay, out.taz, k, o.torque_a);
      store(out.tbx, out.tby, out.tbz, k, o.torque_b);
      s.virial_jkr += o.d * o.F_jkr;
      s.virial_damp += o.d * o.F_damp;
      s.force_jkr += o.F_jkr;
      if (o.x > 0) { s.force_positive += o.F_jkr; ++s.n_positive; }
      s.roll += o.lost.roll;
      s.slide += o.lost.slide;
      s.twist += o.lost.twist;
      s.damp += o.F_damp * o.F_damp * inv_damp * damping_dt;  // c v_n² Δt
    }
    return s;
  });
}

void GatherIndex::build(const ContactMap& c, std::size_t n) {
  const std::size_t nc = c.size();
  start_.assign(n + 1, 0);
  for (std::size_t s = 0; s < nc; ++s) { ++start_[c.a[s] + 1]; ++start_[c.b[s] + 1]; }
  for (std::size_t k = 0; k < n; ++k) start_[k + 1] += start_[k];
  entries_.resize(2 * nc);
  std::vector<std::int64_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t s = 0; s < nc; ++s) {  // slot order within each particle: fixed summation order
    entries_[fill[c.a[s]]++] = static_cast<std::int64_t>(2 * s);
    entries_[fill[c.b[s]]++] = static_cast<std::int64_t>(2 * s + 1);
  }
  stale_ = false;
}

double GatherIndex::gather(Particles& p, const SlotOutputs& out, const Domain& dom) const {
  const auto n = static_cast<std::int64_t>(p.size());
  double t2max = 0;
#pragma omp parallel for schedule(static) reduction(max : t2max) if (dom.parallel(n))
  for (std::int64_t k = 0; k < n; ++k) {
    Vec3 f, t;
    for (std::int64_t e = start_[k]; e < start_[k + 1]; ++e) {
      const auto s = static_cast<std::size_t>(entries_[e] >> 1);
      if (entries_[e] & 1) {  // side b
        f -= out.force(s);
        t += out.torque_b(s);
      } else {
        f += out.force(s);
        t += out.torque_a(s);
      }
    }
    store(p.fx, p.fy, p.fz, k, f);
    store(p.tx, p.ty, p.tz, k, t);
    t2max = std::max(t2max, dot(t, t));
  }
  return t2max;
}

}  // namespace dustdem
