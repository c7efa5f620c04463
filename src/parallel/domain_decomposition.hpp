#pragma once
// The particles and contacts one rank holds under a decomposition of the box into bricks
// (parallel/decomposition.hpp): its own particles first, storage [0, n_owned), then ghosts —
// copies of the other ranks' particles within `halo` of its brick (the Verlet cutoff: every
// pair that can touch before the next neighbour rebuild, and every partner of a contact) —
// and every contact with at least one own end. A contact between two ranks lives on both and
// is evaluated on both from bitwise the same inputs (the ghost holds its owner's exact values,
// and the kernel's path does not depend on the slot: engine/contact_force_pass.hpp), so both
// copies of its spring state stay identical without being sent back and forth.
//
// At each neighbour rebuild the decomposition is recomputed from the particles (quantile
// cuts) and every rank sends its particles to their new owners with the contacts that touch
// them, and the ghost lists are made afresh; in between, only the ghosts' positions,
// velocities and angular velocities are sent, once per step.
#include <cstdint>
#include <vector>

#include "parallel/communicator.hpp"
#include "parallel/decomposition.hpp"
#include "state/contact_map.hpp"
#include "state/particles.hpp"
#include "state/slot_outputs.hpp"

namespace dustdem {

class DomainDecomposition {
 public:
  DomainDecomposition(const Communicator& comm, double halo) : comm_(comm), halo_(halo) {}

  // Every rank holds the same whole state (the start, or a checkpoint every rank read):
  // keeps this rank's share. Then as redistribute.
  void scatter_whole(Particles& p, ContactMap& c, SlotOutputs& out, double L);
  // At a neighbour rebuild: new cuts, particles to their new owners with their contacts, new
  // ghosts. Particles [0, n_owned()) are this rank's afterwards, in id order.
  // The contacts' slot outputs travel with them (`out` follows `c`).
  void redistribute(Particles& p, ContactMap& c, SlotOutputs& out, double L);
  // Once per step after the drift: the ghosts' x, v, ω, q from their owners.
  void update_ghosts(Particles& p) const;

  std::size_t n_owned() const { return n_owned_; }
  const Decomposition& decomposition() const { return decomposition_; }
  const Communicator& comm() const { return comm_; }
  // max / mean owned particles over the ranks, at the last redistribution.
  double imbalance() const { return imbalance_; }
  std::int64_t redistributions() const { return redistributions_; }

  // Own particles that moved to another rank, summed over ranks and redistributions.
  std::int64_t migrations() const { return migrations_; }

  // The whole state by particle id, gathered on every rank, or on rank 0 only (empty elsewhere).
  Particles gather_owned(const Particles& p, bool everywhere = true) const;
  // The whole state on rank 0 (empty elsewhere: at 2^24 it is ~7 GB), by particle id: particles
  // (all fields), and the contacts (each from the rank that owns its end a) with their slot
  // outputs, indexed into `whole`.
  void gather_whole(const Particles& p, const ContactMap& c, const SlotOutputs& out, Particles& whole, ContactMap& whole_c,
                    SlotOutputs& whole_out) const;
  // Every contact's key and spring state (kContactFields), by key, gathered on every rank;
  // each contact comes from the rank that owns its end a.
  std::vector<std::pair<std::uint64_t, std::vector<double>>> gather_contacts(const ContactMap& c) const;

 private:
  void redistribute_marked(Particles& p, ContactMap& c, SlotOutputs& out, double L, const std::vector<char>& mine);
  const Communicator& comm_;
  double halo_;
  Decomposition decomposition_;
  std::size_t n_owned_ = 0;
  std::vector<int> partners_;                        // ranks we exchange ghosts with
  std::vector<std::vector<std::int64_t>> send_;      // per partner: own particles it holds as ghosts
  std::vector<std::size_t> recv_begin_, recv_count_;  // per partner: where its ghosts lie here
  double imbalance_ = 1.0;
  std::int64_t redistributions_ = 0, migrations_ = 0;
};

}  // namespace dustdem
