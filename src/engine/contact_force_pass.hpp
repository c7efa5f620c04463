#pragma once
// MODEL §5 steps 5-6: the slot loop that evaluates every contact with the kernel of
// kernels/contact_kernel.hpp, writes its results into SlotOutputs and returns the sums the
// pressure and the energy ledger need; then the gather that adds the per-slot results to the
// particles in a fixed order (DESIGN example 5: race-free and thread-count independent).
#include <cstdint>
#include <limits>
#include <vector>

#include "contact_kernel.hpp"
#include "engine/domain.hpp"
#include "state/contact_map.hpp"
#include "state/particles.hpp"
#include "state/slot_outputs.hpp"

namespace dustdem {

struct ForcePassSums {
  double virial_jkr = 0, virial_damp = 0, force_jkr = 0, force_positive = 0;  // Σ d F_N, Σ d F_D, Σ F_N, Σ_{x>0} F_N
  double roll = 0, slide = 0, twist = 0, damp = 0;                           // dissipated in this pass [J]
  std::int64_t n_positive = 0, broken = 0;
  ForcePassSums& operator+=(const ForcePassSums& o);
};

// Evaluates every slot; the contacts' spring state (the pointers, turned with their particles
// and corrected; φ; n_prev) advances in place. Broken contacts get zero outputs, their turned
// pointers and out.broken = 1 (the caller removes them and books their springs' energy).
// `damping_dt` is the step over which the damping dissipation F_D²/c Δt is booked. Slots from
// `first_new` on were created in this step: their pointers do not turn and their twist does not
// advance (MODEL §4.1, §4.3: all three displacements are zero at creation). The pass's sums are added, block by block, to `init`.
// Contacts go through the vector kernel (kernels/contact_kernel_lanes.hpp) W at a time; the
// lanes it flags, and the tail of the last block, through the scalar kernel.
// Under a domain decomposition only the contacts whose end a is one of the rank's own
// particles (index < `owned`) are added to the sums; each contact is then booked once.
// The contact records of SlotOutputs (its field table: d, x, F_jkr, F_damp and the forces and
// torques per slot) are written only with `keep_records`: no step reads them, only the
// observers (snapshots, checkpoints), and their stores cost up to 9 % of the pass
// (bench/RESULTS.md, sessions 17 and 23). Without it they are not current; the end records the
// gather reads (SlotOutputs::ends), and every sum, are the same either way.
ForcePassSums evaluate_contacts(const ContactLaw& law, const Particles& p, ContactMap& c, const Domain& dom, double Ldot,
                                double damping_dt, std::size_t first_new, SlotOutputs& out, ForcePassSums init,
                                std::int32_t owned = std::numeric_limits<std::int32_t>::max(), bool keep_records = true);

// The same pass with every contact through the scalar kernel (kernels/contact_kernel.hpp): the
// reference the vector pass is tested and benchmarked against.
ForcePassSums evaluate_contacts_scalar(const ContactLaw& law, const Particles& p, ContactMap& c, const Domain& dom, double Ldot,
                                       double damping_dt, std::size_t first_new, SlotOutputs& out, ForcePassSums init);

// Which slot results each particle sums, and in which order: for particle k the entries
// 2 slot + side (0: end a, 1: end b), in the order of the partners' ids — a fixed summation
// order per particle that is a property of the contact network alone, not of the slot order
// (which depends on storage order, rebuild schedule and, under MPI, the rank). Up to
// `capacity` entries per particle in one row each (grown when a particle needs more); kept
// up to date from the ContactMap's change log, rebuilt only when the log cannot say.
class GatherIndex {
 public:
  // Follows c's changes since the last sync (or rebuilds); then c's log is spent.
  void sync(ContactMap& c, std::size_t n_particles);
  // F and T of every particle from the slot outputs' end records (SlotOutputs::ends).
  void gather(Particles& p, const SlotOutputs& out, const Domain& dom) const;
  // The same for particles [begin, end) only, on the calling thread (the step fuses it with
  // the second kick block by block, so the kick reads F and T from L1).
  void gather_range(Particles& p, const SlotOutputs& out, std::int64_t begin, std::int64_t end) const;
  std::int64_t rebuilds() const { return rebuilds_; }

 private:
  void rebuild(const ContactMap& c, std::size_t n_particles);
  void add(std::int32_t particle, std::int32_t entry, std::int64_t partner);
  void remove(std::int32_t particle, std::int32_t entry);
  void renumber(std::int32_t particle, std::int32_t from, std::int32_t to);
  // 32-bit counts and entries, rows of 4 to start with: the gather reads a particle's whole
  // row, so a row of 4 entries is 16 bytes where 8 int64 entries were a 64-byte line (the
  // BCCA start has ⟨Z⟩ ≈ 2). A rebuild that finds a particle with 4 or more contacts doubles
  // every row (8 or 16 entries in compressed states: 32 or 64 bytes).
  std::int64_t capacity_ = 4;
  std::vector<std::int32_t> count_;  // entries per particle
  std::vector<std::int32_t> entry_;  // 2 slot + side; row k: [k capacity, k capacity + count_[k])
  std::vector<std::int64_t> partner_;  // the partner's id of each entry: the row's order
  std::int64_t rebuilds_ = 0;
};

}  // namespace dustdem
