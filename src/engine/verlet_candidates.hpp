#pragma once
// The Verlet-candidate list (DESIGN "where the time goes"): the pairs within 2r1 + skin that
// are not in contact, rebuilt (and the particles Morton re-sorted) only when the largest
// possible approach since the last rebuild could exceed the skin; between rebuilds only
// these pairs are tested for new contacts (MODEL §5 step 4).
#include <cstdint>
#include <vector>

#include "engine/domain.hpp"
#include "normal_law.hpp"
#include "state/candidate_pair.hpp"
#include "state/contact_map.hpp"
#include "state/particles.hpp"

namespace dustdem {

class VerletCandidates {
 public:
  VerletCandidates() = default;
  VerletCandidates(double skin, double cutoff) : skin_(skin), cutoff_(cutoff) {}

  // Restores the checkpointed part (bookkeeping, not physics, that a resumed run needs).
  void restore(std::vector<CandidatePair> pairs, double L_build, double drift_bound, std::int64_t rebuilds);
  const std::vector<CandidatePair>& pairs() const { return pairs_; }
  double L_build() const { return L_build_; }
  double drift_bound() const { return drift_bound_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  double cutoff() const { return cutoff_; }

  // After a drift: every particle moved by at most `max_displacement`.
  void add_drift(double max_displacement) { drift_bound_ += max_displacement; }
  // A pair can approach by at most 2 × (largest displacement) + √3 ΔL (image motion).
  bool stale(double L) const;
  // New candidates; with `resort` the particles (and the contacts' indices and slots) are
  // first put in Morton order. Returns true if the storage order changed.
  bool rebuild(Particles& p, ContactMap& c, Domain& dom, bool resort);
  // A broken contact's pair goes back to the list.
  void add(CandidatePair pr) { pairs_.push_back(pr); }
  // The candidates that now touch (law.forms), in list order, removed from the list. W pairs
  // at a time through the lanes; the last pairs, fewer than W, one by one.
  std::vector<CandidatePair> take_touching(const Particles& p, const Domain& dom, const JkrNormalLaw& law);

 private:
  double skin_ = 0, cutoff_ = 0;
  std::vector<CandidatePair> pairs_;
  double L_build_ = 0, drift_bound_ = 0;
  std::int64_t rebuilds_ = 0;
};

}  // namespace dustdem
