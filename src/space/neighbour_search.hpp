#pragma once
// Cell list over Morton-ordered cells with a skin (MODEL §6.4, DESIGN "where the time goes").
// At a rebuild the particles are binned into cells of edge ≥ cutoff, sorted by the cell's
// Morton key, and every pair closer than the cutoff (minimum image) becomes a candidate.
// Between rebuilds only candidates are tested for new contacts.
#include <cstdint>
#include <vector>

#include "state/candidate_pair.hpp"
#include "state/particles.hpp"

namespace dustdem {

class NeighbourSearch {
 public:
  // Morton order of the particles for box edge L and cell edge ≥ cutoff: order[k] = storage
  // index of the k-th particle in (cell key, id) order. Throws if the box holds < 3 cells.
  std::vector<std::int64_t> morton_order(const Particles& p, double L, double cutoff);
  // The particles were permuted into the order morton_order just returned (and nothing else
  // changed): the next candidate_pairs reuses that binning instead of binning again.
  void particles_permuted();
  // All pairs (a < b) with minimum-image distance < cutoff, in a deterministic order
  // independent of the thread count: cell by cell in Morton order.
  std::vector<CandidatePair> candidate_pairs(const Particles& p, double L, double cutoff);

 private:
  void bin(const Particles& p, double L, double cutoff);
  int n_cells_ = 0;
  std::vector<std::uint64_t> cell_key_;     // per particle
  std::vector<std::int64_t> sorted_;        // particles sorted by (key, id)
  std::vector<std::uint64_t> run_key_;      // distinct occupied keys, ascending
  std::vector<std::int64_t> run_start_;     // start of each run in sorted_ (+ end sentinel)
  bool binned_ = false;                     // the binning above is still that of the particles
  double binned_L_ = 0, binned_cutoff_ = 0;
};

}  // namespace dustdem
