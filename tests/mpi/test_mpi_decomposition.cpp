// Run under `mpirun -np R`: a 2^10 BCCA compressed for 2×10⁴ steps on R ranks (bricks,
// ghosts, migration at every rebuild) must end in bitwise the state of the same run in one
// process — every particle, by id: position, velocity, angular velocity, orientation, force,
// torque — with the same number of contacts. Exit 0 when it does; rank 0 reports.
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "aggregate/aggregate.hpp"
#include "engine/simulation.hpp"
#include "parallel/communicator.hpp"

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
    for (long k = 0; k < steps; k += 1000) {
      dd.run(std::min(1000L, steps - k));
      worst_imbalance = std::max(worst_imbalance, dd.decomposition()->imbalance());
    }
    const Particles whole = dd.whole_particles();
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
      std::printf("ranks %d (grid %d x %d x %d), %ld steps: phi %.4f, contacts %lld (one process %zu), "
                  "particles differing from one process: %zu of %zu\n",
                  comm.size(), dd.decomposition()->decomposition().grid().nx, dd.decomposition()->decomposition().grid().ny,
                  dd.decomposition()->decomposition().grid().nz, steps, one.filling_factor(), static_cast<long long>(contacts),
                  one.contacts().size(), differ, ref.size());
      std::printf("rank 0: %zu own particles and %zu ghosts at the start; redistributions %lld; worst imbalance "
                  "(max/mean own particles) %.3f; sent %lld bytes, %.3f s in communication\n",
                  owned_start, local_start - owned_start, static_cast<long long>(dd.decomposition()->redistributions()),
                  worst_imbalance, static_cast<long long>(comm.bytes_sent()), comm.seconds_in_communication());
      status = (differ == 0 && contacts == static_cast<std::int64_t>(one.contacts().size())) ? 0 : 1;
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
