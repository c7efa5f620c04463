// Run under `mpirun -np R`: a 2^10 BCCA compressed for 2×10⁴ steps on R ranks (bricks,
// ghosts, migration at every rebuild) must end in bitwise the state of the same run in one
// process — every particle, by id: position, velocity, angular velocity, force, torque — and
// every contact, by key: both contact pointers, twist angle, previous normal
// (the springs travel with the particles that cross brick faces). On R > 1 it also requires
// that particles did migrate and that contacts did straddle a brick face, some of them the
// periodic face at the same time. Exit 0 when all holds; rank 0 reports.
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <utility>
#include <vector>
#include <exception>

#include "aggregate/aggregate.hpp"
#include "engine/simulation.hpp"
#include "parallel/communicator.hpp"
#include "space/periodic_box.hpp"

using namespace dustdem;

namespace {

SimulationConfig compressing() {
  SimulationConfig c;
  c.cv = 2e-4;  // fast: particles cross brick faces, contacts form and break
  c.kn = 0.01;
  c.parallel_min = 0;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const Communicator& comm = Communicator::world();
  const long steps = argc > 1 ? std::atol(argv[1]) : 20000;
  int status = 0;
  try {
    const Aggregate agg = generate_aggregate(AggregateType::Bcca, 1024, 21, 1e-7);
    Simulation dd(compressing(), agg.positions, agg.bonds);
    dd.decompose(comm);
    const std::size_t owned_start = dd.decomposition()->n_owned(), local_start = dd.particles().size();
    double worst_imbalance = dd.decomposition()->imbalance();
    std::int64_t straddling = 0, straddling_periodic = 0;  // the most seen at once (samples every 100 steps)
    for (long k = 0; k < steps; k += 100) {
      dd.run(std::min(100L, steps - k));
      worst_imbalance = std::max(worst_imbalance, dd.decomposition()->imbalance());
      const auto& p = dd.particles();
      const auto& c = dd.contacts();
      const auto n_owned = dd.decomposition()->n_owned();
      std::int64_t across = 0, across_periodic = 0;  // counted where end a is own and end b a ghost
      for (std::size_t s = 0; s < c.size(); ++s) {
        const auto a = static_cast<std::size_t>(c.a[s]), b = static_cast<std::size_t>(c.b[s]);
        if (a >= n_owned || b < n_owned) continue;
        ++across;
        const MinimumImage im = minimum_image({p.x[a] - p.x[b], p.y[a] - p.y[b], p.z[a] - p.z[b]}, dd.box_length(), 1.0 / dd.box_length());
        if (im.shift.x != 0 || im.shift.y != 0 || im.shift.z != 0) ++across_periodic;
      }
      straddling = std::max(straddling, comm.sum(across));
      straddling_periodic = std::max(straddling_periodic, comm.sum(across_periodic));
    }
    const Particles whole = dd.whole_particles();
    const auto springs = dd.decomposition()->gather_contacts(dd.contacts());
    const std::int64_t contacts = dd.total_contacts();
    if (comm.rank() == 0) {
      Simulation one(compressing(), agg.positions, agg.bonds);
      one.run(steps);
      Particles ref = one.particles();
      std::vector<std::int64_t> order(ref.size());
      for (std::size_t k = 0; k < ref.size(); ++k) order[static_cast<std::size_t>(ref.id[k])] = static_cast<std::int64_t>(k);
      ref.permute(order);  // by id, as `whole`
      std::size_t differ = 0;
      for (std::size_t k = 0; k < ref.size(); ++k) {
        bool same = whole.id[k] == ref.id[k];
        for (const auto& f : kParticleFields) same = same && (whole.*f.member)[k] == (ref.*f.member)[k];
        differ += same ? 0 : 1;
      }
      std::vector<std::pair<std::uint64_t, std::vector<double>>> springs_one;
      for (std::size_t s = 0; s < one.contacts().size(); ++s) {
        std::vector<double> f;
        for (const auto& field : kContactFields) f.push_back((one.contacts().*field.member)[s]);
        springs_one.push_back({one.contacts().key[s], f});
      }
      std::sort(springs_one.begin(), springs_one.end());
      const bool same_springs = springs == springs_one;
      std::printf("ranks %d (grid %d x %d x %d), %ld steps: phi %.4f, contacts %lld (one process %zu), "
                  "particles differing from one process: %zu of %zu\n",
                  comm.size(), dd.decomposition()->decomposition().grid().nx, dd.decomposition()->decomposition().grid().ny,
                  dd.decomposition()->decomposition().grid().nz, steps, one.filling_factor(), static_cast<long long>(contacts),
                  one.contacts().size(), differ, ref.size());
      std::printf("contacts by key: %s; the most contacts straddling a brick face at once %lld, of them across the "
                  "periodic face too %lld; particles migrated %lld\n",
                  same_springs ? "every spring state bitwise the one-process one" : "SPRING STATES DIFFER",
                  static_cast<long long>(straddling), static_cast<long long>(straddling_periodic),
                  static_cast<long long>(dd.decomposition()->migrations()));
      std::printf("rank 0: %zu own particles and %zu ghosts at the start; redistributions %lld; worst imbalance "
                  "(max/mean own particles) %.3f; sent %lld bytes, %.3f s in communication\n",
                  owned_start, local_start - owned_start, static_cast<long long>(dd.decomposition()->redistributions()),
                  worst_imbalance, static_cast<long long>(comm.bytes_sent()), comm.seconds_in_communication());
      const bool exercised = comm.size() == 1 || (straddling > 0 && straddling_periodic > 0 && dd.decomposition()->migrations() > 0);
      status = (differ == 0 && same_springs && contacts == static_cast<std::int64_t>(one.contacts().size()) && exercised) ? 0 : 1;
      if (status) std::printf("FAILED: the decomposed run is not bitwise the one-process run\n");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rank %d: %s\n", comm.rank(), e.what());
    std::fflush(stderr);
    Communicator::abort_all(2);
  }
  Communicator::finalize();
  return status;
}
