#include "engine/verlet_candidates.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "engine/particle_fields.hpp"
#include "simd_lanes.hpp"

namespace dustdem {

void VerletCandidates::restore(std::vector<CandidatePair> pairs, double L_build, double drift_bound, std::int64_t rebuilds) {
  pairs_ = std::move(pairs);
  L_build_ = L_build;
  drift_bound_ = drift_bound;
  rebuilds_ = rebuilds;
}

bool VerletCandidates::stale(double L) const { return 2 * drift_bound_ + std::sqrt(3.0) * (L_build_ - L) > skin_; }

bool VerletCandidates::rebuild(Particles& p, ContactMap& c, Domain& dom, bool resort) {
  if (resort) {
    const auto order = dom.morton_order(p, cutoff_);
    p.permute(order);
    dom.particles_permuted();
    std::vector<std::int64_t> new_index(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) new_index[order[k]] = static_cast<std::int64_t>(k);
    c.remap_particles(new_index);
    // Slots follow the particles (both ends near in memory), in a deterministic order.
    std::vector<std::int64_t> slots(c.size());
    for (std::size_t s = 0; s < slots.size(); ++s) slots[s] = static_cast<std::int64_t>(s);
    std::sort(slots.begin(), slots.end(), [&](std::int64_t u, std::int64_t v) {
      const auto ku = std::minmax(c.a[u], c.b[u]), kv = std::minmax(c.a[v], c.b[v]);
      return ku < kv;
    });
    c.reorder_slots(slots);
  }
  const auto all = dom.candidate_pairs(p, cutoff_);
  pairs_.clear();
  for (const auto& pr : all)
    if (c.find(pair_key(p.id[pr.a], p.id[pr.b])) < 0) pairs_.push_back(pr);
  L_build_ = dom.length();
  drift_bound_ = 0;
  ++rebuilds_;
  return resort;
}

std::vector<CandidatePair> VerletCandidates::take_touching(const Particles& p, const Domain& dom, const JkrNormalLaw& law) {
  using V = lanes::Doubles;
  constexpr auto W = static_cast<std::int64_t>(V::size());
  const auto m = static_cast<std::int64_t>(pairs_.size());
  const std::int64_t groups = m / W;
  const Domain::ImageRule image = dom.image_rule();
  const CandidatePair* pairs = pairs_.data();
  const lanes::ParticleFields fields = particle_fields(p);
  std::vector<std::vector<std::int64_t>> found(static_cast<std::size_t>(omp_get_max_threads()));
#pragma omp parallel if (dom.parallel(m))
  {
    auto& mine = found[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (std::int64_t g = 0; g < groups; ++g) {
      std::int32_t ia[W], ib[W];
      for (std::int64_t i = 0; i < W; ++i) { ia[i] = pairs[g * W + i].a; ib[i] = pairs[g * W + i].b; }
      // The pair vector as the contact pass forms it (MODEL §6.4): the scalar minimum image's
      // operations, so a pair forms here exactly when it would by Domain::separation.
      const lanes::Vec3Lanes<V> r =
          lanes::minimum_image(lanes::load_positions<V>(fields, ia) - lanes::load_positions<V>(fields, ib), image.L, image.inv_L).r;
      const typename V::mask_type touch = law.forms(lanes::dot(r, r));
      if (lanes::stdx::any_of(touch)) [[unlikely]]
        for (std::int64_t i = 0; i < W; ++i)
          if (touch[i]) mine.push_back(g * W + i);
    }
  }
  for (std::int64_t k = groups * W; k < m; ++k) {
    const Vec3 r = dom.separation(p, pairs[k].a, pairs[k].b);
    if (law.forms(dot(r, r))) found[0].push_back(k);
  }
  std::vector<std::int64_t> formed;
  for (auto& v : found) formed.insert(formed.end(), v.begin(), v.end());
  std::sort(formed.begin(), formed.end());
  std::vector<CandidatePair> out;
  out.reserve(formed.size());
  for (auto k : formed) out.push_back(pairs_[k]);
  for (auto it = formed.rbegin(); it != formed.rend(); ++it) {
    pairs_[*it] = pairs_.back();
    pairs_.pop_back();
  }
  return out;
}

}  // namespace dustdem
