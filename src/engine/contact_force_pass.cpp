#include "engine/contact_force_pass.hpp"

#include <algorithm>

namespace dustdem {

namespace {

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

ForcePassSums evaluate_contacts(const ContactLaw& law, const Particles& p, ContactMap& c, const Domain& dom, double Ldot,
                                double damping_dt, std::size_t first_new, SlotOutputs& out, ForcePassSums init) {
  const std::size_t nc = c.size();
  out.resize(nc);
  const double inv_damp = law.damping > 0 ? 1.0 / law.damping : 0.0;
  const auto split = static_cast<std::int64_t>(std::min(first_new, nc));
  return dom.sum_blocks(static_cast<std::int64_t>(nc), init, [&](std::int64_t begin, std::int64_t end) __attribute__((flatten)) {
    // The slot loop is written out whole, over local restrict pointers declared here: the
    // compiler then knows no store of the loop aliases another array or the law (a lambda
    // capture or a reference would hide that, measured 8-10 % slower).
    const ContactLaw settled = law;
    ContactLaw fresh = law;  // the kernel's Δt serves only the twist increment
    fresh.dt = 0;
    const Domain::ImageRule image = dom.image_rule();
    const std::int32_t* __restrict ca = c.a.data();
    const std::int32_t* __restrict cb = c.b.data();
    double* __restrict bax = c.bax.data();
    double* __restrict bay = c.bay.data();
    double* __restrict baz = c.baz.data();
    double* __restrict bbx = c.bbx.data();
    double* __restrict bby = c.bby.data();
    double* __restrict bbz = c.bbz.data();
    double* __restrict phi = c.phi.data();
    double* __restrict npx = c.npx.data();
    double* __restrict npy = c.npy.data();
    double* __restrict npz = c.npz.data();
    double* __restrict ofx = out.fx.data();
    double* __restrict ofy = out.fy.data();
    double* __restrict ofz = out.fz.data();
    double* __restrict otax = out.tax.data();
    double* __restrict otay = out.tay.data();
    double* __restrict otaz = out.taz.data();
    double* __restrict otbx = out.tbx.data();
    double* __restrict otby = out.tby.data();
    double* __restrict otbz = out.tbz.data();
    double* __restrict od = out.d.data();
    double* __restrict ox = out.x.data();
    double* __restrict ofn = out.F_jkr.data();
    double* __restrict ofd = out.F_damp.data();
    std::uint8_t* __restrict obroken = out.broken.data();
    const double* __restrict px = p.x.data();
    const double* __restrict py = p.y.data();
    const double* __restrict pz = p.z.data();
    const double* __restrict vx = p.vx.data();
    const double* __restrict vy = p.vy.data();
    const double* __restrict vz = p.vz.data();
    const double* __restrict wx = p.wx.data();
    const double* __restrict wy = p.wy.data();
    const double* __restrict wz = p.wz.data();
    const double* __restrict qw = p.qw.data();
    const double* __restrict qx = p.qx.data();
    const double* __restrict qy = p.qy.data();
    const double* __restrict qz = p.qz.data();
    ForcePassSums s;
    for (std::int64_t k = begin; k < end; ++k) {
      const std::int32_t a = ca[k], b = cb[k];
      const MinimumImage im = minimum_image({px[a] - px[b], py[a] - py[b], pz[a] - pz[b]}, image.L, image.inv_L);
      const ContactInput in{im.r,
                            Vec3{vx[a] - vx[b], vy[a] - vy[b], vz[a] - vz[b]} - Ldot * im.shift,  // MODEL §6.4
                            {wx[a], wy[a], wz[a]},
                            {wx[b], wy[b], wz[b]},
                            {qw[a], qx[a], qy[a], qz[a]},
                            {qw[b], qx[b], qy[b], qz[b]}};
      ContactState st{{bax[k], bay[k], baz[k]}, {bbx[k], bby[k], bbz[k]}, phi[k], {npx[k], npy[k], npz[k]}};
      const ContactOutput o = evaluate_contact(k < split ? settled : fresh, in, st);
      od[k] = o.d;
      ox[k] = o.x;
      if (o.broken) {
        obroken[k] = 1;
        ++s.broken;
        ofn[k] = ofd[k] = 0;
        ofx[k] = ofy[k] = ofz[k] = 0;
        otax[k] = otay[k] = otaz[k] = 0;
        otbx[k] = otby[k] = otbz[k] = 0;
        continue;
      }
      if (o.lost.pointers_moved) {  // rare: write the corrected pointers back
        bax[k] = st.body_a.x; bay[k] = st.body_a.y; baz[k] = st.body_a.z;
        bbx[k] = st.body_b.x; bby[k] = st.body_b.y; bbz[k] = st.body_b.z;
      }
      phi[k] = st.phi;
      npx[k] = st.n_prev.x; npy[k] = st.n_prev.y; npz[k] = st.n_prev.z;
      ofn[k] = o.F_jkr;
      ofd[k] = o.F_damp;
      ofx[k] = o.force_a.x; ofy[k] = o.force_a.y; ofz[k] = o.force_a.z;
      otax[k] = o.torque_a.x; otay[k] = o.torque_a.y; otaz[k] = o.torque_a.z;
      otbx[k] = o.torque_b.x; otby[k] = o.torque_b.y; otbz[k] = o.torque_b.z;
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
