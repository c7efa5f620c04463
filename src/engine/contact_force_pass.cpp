#include "engine/contact_force_pass.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "contact_kernel_lanes.hpp"
#include "engine/particle_fields.hpp"

namespace dustdem {

namespace {

void store(DoubleArray& x, DoubleArray& y, DoubleArray& z, std::size_t k, Vec3 v) {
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

namespace {

using V = lanes::Doubles;
using Mask = V::mask_type;
constexpr auto kLanes = static_cast<std::int64_t>(V::size());
static_assert(Domain::kBlock % kLanes == 0, "lanes never straddle a reduction block");

// The Δt of the twist update, and the law with it, for slot k (MODEL §4.3: a contact made in
// this step, slot ≥ split, does not advance φ).
struct StepLaws {
  ContactLaw settled, fresh;
  std::int64_t split;
  StepLaws(const ContactLaw& law, std::int64_t first_new) : settled(law), fresh(law), split(first_new) { fresh.dt = 0; }
  const ContactLaw& at(std::int64_t k) const { return k < split ? settled : fresh; }
};

// The lines at offset h of each stream, for writing. A fold, not a loop over a list of
// pointers (the list was rebuilt on the stack in every lane group: 23 stores and loads around
// the 23 prefetches), and always inlined: out of line, GCC finds the function free of effects
// and drops the call.
template <class... Stream>
[[gnu::always_inline]] inline void prefetch_for_write(std::int64_t h, Stream*... stream) {
  (__builtin_prefetch(stream + h, 1), ...);
}

// Slot k through the scalar kernel: the reference pass, and the vector pass's path for the
// contacts its lanes flag (breaking, past the table, not finite, turning by 0.2 rad or more).
void evaluate_slot(const ContactLaw& law, const Particles& p, ContactMap& c, Domain::ImageRule image, double Ldot,
                   double inv_damp, double damping_dt, std::int64_t k, SlotOutputs& out, ForcePassSums& s) {
  const std::int32_t a = c.a[k], b = c.b[k];
  const MinimumImage im = minimum_image({p.x[a] - p.x[b], p.y[a] - p.y[b], p.z[a] - p.z[b]}, image.L, image.inv_L);
  const ContactInput in{im.r,
                        Vec3{p.vx[a] - p.vx[b], p.vy[a] - p.vy[b], p.vz[a] - p.vz[b]} - Ldot * im.shift,  // MODEL §6.4
                        {p.wx[a], p.wy[a], p.wz[a]},
                        {p.wx[b], p.wy[b], p.wz[b]}};
  ContactState st{{c.pax[k], c.pay[k], c.paz[k]}, {c.pbx[k], c.pby[k], c.pbz[k]}, c.phi[k], {c.npx[k], c.npy[k], c.npz[k]}};
  const ContactOutput o = evaluate_contact(law, in, st);
  out.d[k] = o.d;
  out.x[k] = o.x;
  store(c.pax, c.pay, c.paz, k, st.pointer_a);  // turned even when broken: the removal books their energy
  store(c.pbx, c.pby, c.pbz, k, st.pointer_b);
  if (o.broken) {  // zero outputs; the caller removes the contact
    out.broken[k] = 1;
    ++s.broken;
    out.F_jkr[k] = out.F_damp[k] = 0;
    store(out.fx, out.fy, out.fz, k, {});
    store(out.tax, out.tay, out.taz, k, {});
    store(out.tbx, out.tby, out.tbz, k, {});
    out.store_ends(static_cast<std::size_t>(k), {}, {}, {});
    return;
  }
  c.phi[k] = st.phi;
  store(c.npx, c.npy, c.npz, k, st.n_prev);
  out.F_jkr[k] = o.F_jkr;
  out.F_damp[k] = o.F_damp;
  store(out.fx, out.fy, out.fz, k, o.force_a);
  store(out.tax, out.tay, out.taz, k, o.torque_a);
  store(out.tbx, out.tby, out.tbz, k, o.torque_b);
  out.store_ends(static_cast<std::size_t>(k), o.force_a, o.torque_a, o.torque_b);
  s.virial_jkr += o.d * o.F_jkr;
  s.virial_damp += o.d * o.F_damp;
  s.force_jkr += o.F_jkr;
  if (o.x > 0) { s.force_positive += o.F_jkr; ++s.n_positive; }
  s.roll += o.lost.roll;
  s.slide += o.lost.slide;
  s.twist += o.lost.twist;
  s.damp += o.F_damp * o.F_damp * inv_damp * damping_dt;  // c v_n² Δt
}

double inverse_damping(const ContactLaw& law) { return law.damping > 0 ? 1.0 / law.damping : 0.0; }

}  // namespace

ForcePassSums evaluate_contacts_scalar(const ContactLaw& law, const Particles& p, ContactMap& c, const Domain& dom, double Ldot,
                                       double damping_dt, std::size_t first_new, SlotOutputs& out, ForcePassSums init) {
  const std::size_t nc = c.size();
  out.resize(nc);
  const StepLaws laws(law, static_cast<std::int64_t>(std::min(first_new, nc)));
  const double inv_damp = inverse_damping(law);
  return dom.sum_blocks(static_cast<std::int64_t>(nc), init, [&](std::int64_t begin, std::int64_t end) {
    ForcePassSums s;
    for (std::int64_t k = begin; k < end; ++k) evaluate_slot(laws.at(k), p, c, dom.image_rule(), Ldot, inv_damp, damping_dt, k, out, s);
    return s;
  });
}

namespace {

// The vector pass over slots [0, c.size()), of which [0, live) are contacts and the rest
// padding (their results are dropped). Needs c.size() ≥ W: every block then holds at least
// W slots (Domain::sum_blocks), and a block's last, partial lane group is evaluated as the
// group of its last W slots with the lanes done before masked off. So every contact goes
// through the lanes wherever its slot lies — only the lanes' own flags send one through the
// scalar kernel — and a contact's result does not depend on its slot (the slot order differs
// between runs that differ only in storage or rebuild schedule, or, later, in MPI ranks).
//
// The longest function of the engine, kept whole on purpose: the vector
// loop needs its 25 restrict pointers declared in its own scope (reached through a capture or
// a struct they lose the no-alias promise: 8-10 % slower, measured in session 4). The 9
// particle arrays it only reads, by index, come in a lanes::ParticleFields.
ForcePassSums evaluate_contact_lanes(const ContactLaw& law, const Particles& p, ContactMap& c, const Domain& dom, double Ldot,
                                     double damping_dt, std::size_t first_new, SlotOutputs& out, ForcePassSums init,
                                     std::int64_t live, std::int32_t owned, bool keep_records) {
  const std::size_t nc = c.size();
  out.resize(nc);
  const StepLaws laws(law, static_cast<std::int64_t>(std::min(first_new, nc)));
  const double inv_damp = inverse_damping(law);
  return dom.sum_blocks(static_cast<std::int64_t>(nc), init, [&](std::int64_t begin, std::int64_t end) {
    // Lane sums of the unflagged lanes; the slots the lanes flag are listed and sent through
    // the scalar kernel after the vector loop, outside the scope of its restrict pointers.
    V virial_jkr = 0, virial_damp = 0, force_jkr = 0, force_positive = 0, damp = 0, roll = 0, slide = 0, twist = 0;
    std::int64_t n_positive = 0;
    std::array<std::int64_t, 2 * Domain::kBlock> flagged;  // a block holds < 2 kBlock slots
    std::size_t n_flagged = 0;
    {
    // Local restrict pointers and a local copy of the law: the compiler then knows no store of
    // the loop aliases another array or the law (a capture or a reference would hide that).
    const ContactLaw settled = laws.settled;
    const std::int64_t split = laws.split, n_live = live, n_slots = static_cast<std::int64_t>(nc);
    const std::int32_t own = owned;
    const bool all_own = static_cast<std::size_t>(owned) >= p.size(), records = keep_records;
    const Domain::ImageRule image = dom.image_rule();
    const std::int32_t* __restrict ca = c.a.data();
    const std::int32_t* __restrict cb = c.b.data();
    double* __restrict pax = c.pax.data();
    double* __restrict pay = c.pay.data();
    double* __restrict paz = c.paz.data();
    double* __restrict pbx = c.pbx.data();
    double* __restrict pby = c.pby.data();
    double* __restrict pbz = c.pbz.data();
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
    double* __restrict oends = out.ends.data();
    const lanes::ParticleFields fields = particle_fields(p);
    // Lanes of slots below `done` (the block's last group, moved back to end there) or at and
    // past `live` (padding) are dead: evaluated, but nothing they give is kept.
    std::int64_t done = begin;
    for (std::int64_t g = begin; g < end;) {
      const bool partial = g < done || g + kLanes > n_live;
      // Prefetches two groups ahead: the lines of the 23 slot streams read and written here,
      // which the hardware prefetcher does not keep up with (measured: 1.11x at phi = 0.3 on 1
      // thread). They run on past the block's end into the next block's slots, which this thread
      // usually takes next (1.011 at the 2^14 start and 1.013 at phi = 0.3 on 1 thread, 5 pairs
      // each on the Intel VM). End b's particle is not prefetched: its 9 fields are 9 lines,
      // and prefetching them cost more than it saved (0.89 at phi = 0.3 on 2 threads, session 16).
      if (g + 3 * kLanes <= n_slots) {
        prefetch_for_write(g + 2 * kLanes, pax, pay, paz, pbx, pby, pbz, phi, npx, npy, npz);
        if (records) prefetch_for_write(g + 2 * kLanes, od, ox, ofn, ofd, ofx, ofy, ofz, otax, otay, otaz, otbx, otby, otbz);
      }
      const lanes::ParticleLanes<V> pa = lanes::load_particles<V>(fields, ca + g), pb = lanes::load_particles<V>(fields, cb + g);
      // MODEL §6.4 minimum image and relative velocity.
      const lanes::MinimumImageLanes<V> im = lanes::minimum_image(pa.x - pb.x, image.L, image.inv_L);
      const lanes::LaneInput<V> in{im.r, (pa.v - pb.v) - Ldot * im.shift, pa.w, pb.w,
                                   V([&](auto i) { return g + static_cast<std::int64_t>(i) < split ? settled.dt : 0.0; })};
      lanes::LaneState<V> st{lanes::load3<V>(pax + g, pay + g, paz + g), lanes::load3<V>(pbx + g, pby + g, pbz + g),
                             lanes::load<V>(phi + g), lanes::load3<V>(npx + g, npy + g, npz + g)};
      const lanes::LaneOutput<V> o = lanes::evaluate_contact_lanes(settled, in, st);
      Mask keep = !o.scalar, rare = o.scalar;
      if (partial) [[unlikely]] {
        const V lane_index([](auto i) { return static_cast<double>(static_cast<int>(i)); });
        const Mask alive = lane_index >= static_cast<double>(done - g) && lane_index < static_cast<double>(n_live - g);
        keep = keep && alive;
        rare = rare && alive;
      }
      if (records) {
        lanes::store(od + g, o.d, keep);
        lanes::store(ox + g, o.x, keep);
        lanes::store(ofn + g, o.F_jkr, keep);
        lanes::store(ofd + g, o.F_damp, keep);
        lanes::store3(ofx + g, ofy + g, ofz + g, o.force_a, keep);
        lanes::store3(otax + g, otay + g, otaz + g, o.torque_a, keep);
        lanes::store3(otbx + g, otby + g, otbz + g, o.torque_b, keep);
      }
      lanes::store_end_records(oends + 2 * SlotOutputs::kEndWidth * g, o.force_a, o.torque_a, o.torque_b, keep);
      lanes::store(phi + g, st.phi, keep);
      lanes::store3(pax + g, pay + g, paz + g, st.pointer_a, keep);
      lanes::store3(pbx + g, pby + g, pbz + g, st.pointer_b, keep);
      lanes::store3(npx + g, npy + g, npz + g, st.n_prev, keep);
      // Under a domain decomposition a contact is booked by the rank that owns its end a.
      Mask booked = keep;
      if (!all_own) [[unlikely]]
        booked = booked && V([&](auto i) { return ca[g + static_cast<std::int64_t>(i)] < own ? 1.0 : 0.0; }) > 0.0;
      lanes::stdx::where(booked, virial_jkr) += o.d * o.F_jkr;
      lanes::stdx::where(booked, virial_damp) += o.d * o.F_damp;
      lanes::stdx::where(booked, force_jkr) += o.F_jkr;
      const Mask positive = booked && o.x > 0.0;
      lanes::stdx::where(positive, force_positive) += o.F_jkr;
      n_positive += lanes::stdx::popcount(positive);
      lanes::stdx::where(booked, damp) += o.F_damp * o.F_damp * inv_damp * damping_dt;  // c v_n² Δt
      lanes::stdx::where(booked, roll) += o.roll;
      lanes::stdx::where(booked, slide) += o.slide;
      lanes::stdx::where(booked, twist) += o.twist;
      if (lanes::stdx::any_of(rare)) [[unlikely]]
        for (std::int64_t i = 0; i < kLanes; ++i)
          if (rare[i]) flagged[n_flagged++] = g + i;
      g += kLanes;
      if (g < end && g + kLanes > end) {  // a partial group left: take the block's last W slots
        done = g;
        g = end - kLanes;
      }
    }
    }
    ForcePassSums rare;
    for (std::size_t f = 0; f < n_flagged; ++f) {
      ForcePassSums one;
      evaluate_slot(laws.at(flagged[f]), p, c, dom.image_rule(), Ldot, inv_damp, damping_dt, flagged[f], out, one);
      if (c.a[flagged[f]] < owned) rare += one;
      else rare.broken += one.broken;  // removed here all the same; booked by the owner of end a
    }
    ForcePassSums s;
    s.virial_jkr = lanes::stdx::reduce(virial_jkr);
    s.virial_damp = lanes::stdx::reduce(virial_damp);
    s.force_jkr = lanes::stdx::reduce(force_jkr);
    s.force_positive = lanes::stdx::reduce(force_positive);
    s.n_positive = n_positive;
    s.damp = lanes::stdx::reduce(damp);
    s.roll = lanes::stdx::reduce(roll);
    s.slide = lanes::stdx::reduce(slide);
    s.twist = lanes::stdx::reduce(twist);
    s += rare;
    return s;
  }, &dom.contact_split());
}

}  // namespace

ForcePassSums evaluate_contacts(const ContactLaw& law, const Particles& p, ContactMap& c, const Domain& dom, double Ldot,
                                double damping_dt, std::size_t first_new, SlotOutputs& out, ForcePassSums init, std::int32_t owned,
                                bool keep_records) {
  const auto nc = static_cast<std::int64_t>(c.size());
  if (nc >= kLanes || nc == 0)
    return evaluate_contact_lanes(law, p, c, dom, Ldot, damping_dt, first_new, out, init, nc, owned, keep_records);
  // Fewer contacts than lanes: through the lanes on a copy padded with repeats of slot 0.
  ContactMap padded;
  padded.a = c.a;
  padded.b = c.b;
  for (const auto& f : kContactFields) padded.*f.member = c.*f.member;
  for (std::int64_t k = nc; k < kLanes; ++k) {
    padded.a.push_back(c.a[0]);
    padded.b.push_back(c.b[0]);
    for (const auto& f : kContactFields) (padded.*f.member).push_back((c.*f.member)[0]);
  }
  SlotOutputs padded_out;
  const ForcePassSums s = evaluate_contact_lanes(law, p, padded, dom, Ldot, damping_dt, first_new, padded_out, init, nc, owned, true);
  out.resize(static_cast<std::size_t>(nc));
  for (std::int64_t k = 0; k < nc; ++k) {
    for (const auto& f : kContactFields) (c.*f.member)[k] = (padded.*f.member)[k];
    for (const auto& f : kSlotOutputFields) (out.*f.member)[k] = (padded_out.*f.member)[k];
    out.broken[k] = padded_out.broken[k];
  }
  std::copy_n(padded_out.ends.begin(), out.ends.size(), out.ends.begin());  // the first nc slots' records
  return s;
}

namespace {
std::int64_t partner_of(std::uint64_t key, int side) {  // key = (min id) << 32 | (max id); end a has the min id
  return static_cast<std::int64_t>(side == 0 ? key & 0xffffffffu : key >> 32);
}
// The entry of slot s's end a (side 0) or b (side 1); GatherIndex::sync checks s < kMaxSlots.
std::int32_t entry_of(std::int64_t s, int side) { return static_cast<std::int32_t>(2 * s + side); }
constexpr std::size_t kMaxSlots = (std::numeric_limits<std::int32_t>::max() - 1) / 2;

#if defined(__AVX512F__)
// GatherIndex::gather_range for particles [begin, begin + 8m), 8 at a time; returns where the
// scalar loop takes over. Row i's entries are summed in their order, each entry's end record
// (SlotOutputs::ends: [±F, T, 0, 0], one aligned 64-byte line) in one load and one add, so the
// sums are the scalar loop's bit for bit; the 8 sums [F, T] are then transposed to the six
// particle arrays.
std::int64_t gather_lanes(const std::int32_t* __restrict count, const std::int32_t* __restrict entries, std::int64_t capacity,
                          const double* __restrict ends, double* __restrict pfx, double* __restrict pfy,
                          double* __restrict pfz, double* __restrict ptx, double* __restrict pty, double* __restrict ptz,
                          std::int64_t begin, std::int64_t end) {
  std::int64_t k = begin;
  for (; k + 8 <= end; k += 8) {
    __m512d sum[8];
    for (int i = 0; i < 8; ++i) {
      const std::int32_t* row = entries + (k + i) * capacity;
      __m512d s = _mm512_setzero_pd();
      for (std::int32_t j = 0; j < count[k + i]; ++j)
        s = _mm512_add_pd(s, _mm512_load_pd(ends + SlotOutputs::kEndWidth * static_cast<std::size_t>(row[j])));
      sum[i] = s;
    }
    __m512d column[8];  // F_x, F_y, F_z, T_x, T_y, T_z of the 8 particles, then two zero columns
    lanes::transpose_8x8(sum, column);
    _mm512_storeu_pd(pfx + k, column[0]); _mm512_storeu_pd(pfy + k, column[1]); _mm512_storeu_pd(pfz + k, column[2]);
    _mm512_storeu_pd(ptx + k, column[3]); _mm512_storeu_pd(pty + k, column[4]); _mm512_storeu_pd(ptz + k, column[5]);
  }
  return k;
}
#endif
}  // namespace

void GatherIndex::add(std::int32_t particle, std::int32_t entry, std::int64_t partner) {
  const std::int64_t row = particle * capacity_;
  std::int64_t j = count_[particle]++;
  for (; j > 0 && partner_[row + j - 1] > partner; --j) {  // keep the row sorted by partner id
    entry_[row + j] = entry_[row + j - 1];
    partner_[row + j] = partner_[row + j - 1];
  }
  entry_[row + j] = entry;
  partner_[row + j] = partner;
}

void GatherIndex::remove(std::int32_t particle, std::int32_t entry) {
  const std::int64_t row = particle * capacity_, n = count_[particle];
  std::int64_t j = 0;
  while (entry_[row + j] != entry) ++j;
  for (; j + 1 < n; ++j) {
    entry_[row + j] = entry_[row + j + 1];
    partner_[row + j] = partner_[row + j + 1];
  }
  --count_[particle];
}

void GatherIndex::renumber(std::int32_t particle, std::int32_t from, std::int32_t to) {
  const std::int64_t row = particle * capacity_;
  std::int64_t j = 0;
  while (entry_[row + j] != from) ++j;
  entry_[row + j] = to;  // same partner: the order holds
}

void GatherIndex::rebuild(const ContactMap& c, std::size_t n) {
  std::vector<std::int32_t> count(n, 0);
  for (std::size_t s = 0; s < c.size(); ++s) { ++count[c.a[s]]; ++count[c.b[s]]; }
  const std::int64_t most = count.empty() ? 0 : *std::max_element(count.begin(), count.end());
  while (capacity_ < most + 1) capacity_ *= 2;  // room for one more before the next rebuild
  count_.assign(n, 0);
  entry_.assign(n * static_cast<std::size_t>(capacity_), 0);
  partner_.assign(entry_.size(), 0);
  for (std::size_t s = 0; s < c.size(); ++s) {
    add(c.a[s], entry_of(s, 0), partner_of(c.key[s], 0));
    add(c.b[s], entry_of(s, 1), partner_of(c.key[s], 1));
  }
  ++rebuilds_;
}

void GatherIndex::sync(ContactMap& c, std::size_t n) {
  if (c.size() > kMaxSlots)
    throw std::length_error(fmt::format("gather index: {} contacts, more than the {} its 32-bit entries can name", c.size(), kMaxSlots));
  bool full = c.renumbered() || count_.size() != n;
  for (const auto& ch : c.changes()) {
    if (full) break;
    if (ch.insert) {
      if (count_[ch.a] == capacity_ || count_[ch.b] == capacity_) { full = true; break; }  // a row is full: grow
      add(ch.a, entry_of(ch.slot, 0), partner_of(ch.key, 0));
      add(ch.b, entry_of(ch.slot, 1), partner_of(ch.key, 1));
    } else {
      remove(ch.a, entry_of(ch.slot, 0));
      remove(ch.b, entry_of(ch.slot, 1));
      if (ch.last != ch.slot) {
        renumber(ch.a_last, entry_of(ch.last, 0), entry_of(ch.slot, 0));
        renumber(ch.b_last, entry_of(ch.last, 1), entry_of(ch.slot, 1));
      }
    }
  }
  if (full) rebuild(c, n);
  c.forget_changes();
}

void GatherIndex::gather(Particles& p, const SlotOutputs& out, const Domain& dom) const {
  const auto n = static_cast<std::int64_t>(p.size());
  const std::int64_t blocks = (n + Domain::kBlock - 1) / Domain::kBlock;
#pragma omp parallel for schedule(static) if (dom.parallel(n))
  for (std::int64_t blk = 0; blk < blocks; ++blk) gather_range(p, out, blk * Domain::kBlock, std::min(n, (blk + 1) * Domain::kBlock));
}

void GatherIndex::gather_range(Particles& p, const SlotOutputs& out, std::int64_t begin, std::int64_t end) const {
  const std::int32_t* __restrict count = count_.data();
  const std::int32_t* __restrict entries = entry_.data();
  const std::int64_t capacity = capacity_;
  const double* __restrict ends = out.ends.data();
  double* __restrict pfx = p.fx.data();
  double* __restrict pfy = p.fy.data();
  double* __restrict pfz = p.fz.data();
  double* __restrict ptx = p.tx.data();
  double* __restrict pty = p.ty.data();
  double* __restrict ptz = p.tz.data();
  std::int64_t k = begin;
#if defined(__AVX512F__)
  k = gather_lanes(count, entries, capacity, ends, pfx, pfy, pfz, ptx, pty, ptz, begin, end);
#endif
  for (; k < end; ++k) {
    double ft[6] = {0, 0, 0, 0, 0, 0};
    for (std::int64_t e = k * capacity; e < k * capacity + count[k]; ++e) {
      const double* rec = ends + SlotOutputs::kEndWidth * static_cast<std::size_t>(entries[e]);
      for (int q = 0; q < 6; ++q) ft[q] += rec[q];
    }
    pfx[k] = ft[0]; pfy[k] = ft[1]; pfz[k] = ft[2];
    ptx[k] = ft[3]; pty[k] = ft[4]; ptz[k] = ft[5];
  }
}

}  // namespace dustdem
