#include "parallel/communicator.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>

#if defined(DUSTDEM_HAVE_MPI)
#include <mpi.h>
#endif

namespace dustdem {

namespace {

#if defined(DUSTDEM_HAVE_MPI)
bool started_by_mpirun() {
  // Open MPI's launcher sets OMPI_COMM_WORLD_SIZE; PMI launchers (MPICH, Slurm) set PMI_SIZE.
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

struct Timer {
  double& total;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  ~Timer() { total += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
};
#endif

}  // namespace

Communicator& Communicator::world() {
  static Communicator c = [] {
    Communicator w;
#if defined(DUSTDEM_HAVE_MPI)
    if (started_by_mpirun()) {
      int provided = 0;
      // OpenMP threads inside a rank; only the main thread calls MPI.
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
      MPI_Comm_rank(MPI_COMM_WORLD, &w.rank_);
      MPI_Comm_size(MPI_COMM_WORLD, &w.size_);
      w.mpi_ = true;
    }
#endif
    return w;
  }();
  return c;
}

void Communicator::finalize() {
#if defined(DUSTDEM_HAVE_MPI)
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (initialised && !finalised) MPI_Finalize();
#endif
}

void Communicator::abort_all(int code) {
#if defined(DUSTDEM_HAVE_MPI)
  if (world().mpi_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

#if defined(DUSTDEM_HAVE_MPI)
#define DUSTDEM_MPI_OR(serial) \
  if (!mpi_) return serial;    \
  const Timer timer{seconds_};
#else
#define DUSTDEM_MPI_OR(serial) return serial;
#endif

bool Communicator::any(bool mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  int in = mine ? 1 : 0, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
  return out != 0;
#endif
}

double Communicator::max(double mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  double out = 0;
  MPI_Allreduce(&mine, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
#endif
}

double Communicator::sum(double mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  // Gathered and added in rank order: MPI_Allreduce may add in any order.
  const std::vector<double> all = all_gather(std::vector<double>{mine});
  double s = 0;
  for (double v : all) s += v;
  return s;
#endif
}

std::int64_t Communicator::sum(std::int64_t mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  std::int64_t out = 0;
  MPI_Allreduce(&mine, &out, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  return out;
#endif
}

namespace {
#if defined(DUSTDEM_HAVE_MPI)
template <class T>
std::vector<T> gather_all(const std::vector<T>& mine, MPI_Datatype type, int size, std::int64_t& sent) {
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size), 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (int r = 1; r < size; ++r) offsets[static_cast<std::size_t>(r)] = offsets[static_cast<std::size_t>(r - 1)] + counts[static_cast<std::size_t>(r - 1)];
  std::vector<T> all(static_cast<std::size_t>(offsets.back() + counts.back()));
  MPI_Allgatherv(mine.data(), n, type, all.data(), counts.data(), offsets.data(), type, MPI_COMM_WORLD);
  sent += static_cast<std::int64_t>(mine.size() * sizeof(T)) * (size - 1);
  return all;
}
template <class T>
std::vector<T> gather_root(const std::vector<T>& mine, MPI_Datatype type, int rank, int size, std::int64_t& sent) {
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size), 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<T> all;
  if (rank == 0) {
    for (int r = 1; r < size; ++r) offsets[static_cast<std::size_t>(r)] = offsets[static_cast<std::size_t>(r - 1)] + counts[static_cast<std::size_t>(r - 1)];
    all.resize(static_cast<std::size_t>(offsets.back() + counts.back()));
  }
  MPI_Gatherv(mine.data(), n, type, all.data(), counts.data(), offsets.data(), type, 0, MPI_COMM_WORLD);
  if (rank != 0) sent += static_cast<std::int64_t>(mine.size() * sizeof(T));
  return all;
}
#endif
}  // namespace

std::vector<double> Communicator::sum_in_rank_order(const std::vector<double>& mine) const {
  const std::vector<double> all = all_gather(mine);
  std::vector<double> sum(mine.size(), 0.0);
  for (std::size_t r = 0; r + mine.size() <= all.size() && !mine.empty(); r += mine.size())
    for (std::size_t k = 0; k < mine.size(); ++k) sum[k] += all[r + k];
  return sum;
}

std::vector<double> Communicator::gather_to_0(const std::vector<double>& mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  return gather_root(mine, MPI_DOUBLE, rank_, size_, bytes_sent_);
#endif
}

std::vector<std::int64_t> Communicator::gather_to_0(const std::vector<std::int64_t>& mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  return gather_root(mine, MPI_INT64_T, rank_, size_, bytes_sent_);
#endif
}

std::vector<double> Communicator::all_gather(const std::vector<double>& mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  return gather_all(mine, MPI_DOUBLE, size_, bytes_sent_);
#endif
}

std::vector<std::int64_t> Communicator::all_gather(const std::vector<std::int64_t>& mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  return gather_all(mine, MPI_INT64_T, size_, bytes_sent_);
#endif
}

std::vector<std::vector<char>> Communicator::all_to_all(const std::vector<std::vector<char>>& send) const {
  if (static_cast<int>(send.size()) != size_) throw std::logic_error("all_to_all: one buffer per rank");
  DUSTDEM_MPI_OR(send)
#if defined(DUSTDEM_HAVE_MPI)
  std::vector<int> scount(static_cast<std::size_t>(size_)), rcount(scount), soff(scount), roff(scount);
  for (int r = 0; r < size_; ++r) scount[static_cast<std::size_t>(r)] = static_cast<int>(send[static_cast<std::size_t>(r)].size());
  MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::vector<char> sbuf, rbuf;
  for (int r = 0; r < size_; ++r) {
    soff[static_cast<std::size_t>(r)] = static_cast<int>(sbuf.size());
    sbuf.insert(sbuf.end(), send[static_cast<std::size_t>(r)].begin(), send[static_cast<std::size_t>(r)].end());
    if (r != rank_) bytes_sent_ += scount[static_cast<std::size_t>(r)];
  }
  int total = 0;
  for (int r = 0; r < size_; ++r) { roff[static_cast<std::size_t>(r)] = total; total += rcount[static_cast<std::size_t>(r)]; }
  rbuf.resize(static_cast<std::size_t>(total));
  MPI_Alltoallv(sbuf.data(), scount.data(), soff.data(), MPI_CHAR, rbuf.data(), rcount.data(), roff.data(), MPI_CHAR, MPI_COMM_WORLD);
  std::vector<std::vector<char>> recv(static_cast<std::size_t>(size_));
  for (int r = 0; r < size_; ++r)
    recv[static_cast<std::size_t>(r)].assign(rbuf.begin() + roff[static_cast<std::size_t>(r)],
                                             rbuf.begin() + roff[static_cast<std::size_t>(r)] + rcount[static_cast<std::size_t>(r)]);
  return recv;
#endif
}

void Communicator::exchange([[maybe_unused]] const std::vector<int>& partners, [[maybe_unused]] const std::vector<std::vector<double>>& send,
                            [[maybe_unused]] std::vector<std::vector<double>>& recv) const {
  if (!mpi_) return;
#if defined(DUSTDEM_HAVE_MPI)
  const Timer timer{seconds_};
  std::vector<MPI_Request> req(2 * partners.size());
  for (std::size_t k = 0; k < partners.size(); ++k)
    MPI_Irecv(recv[k].data(), static_cast<int>(recv[k].size()), MPI_DOUBLE, partners[k], 7, MPI_COMM_WORLD, &req[k]);
  for (std::size_t k = 0; k < partners.size(); ++k) {
    MPI_Isend(send[k].data(), static_cast<int>(send[k].size()), MPI_DOUBLE, partners[k], 7, MPI_COMM_WORLD, &req[partners.size() + k]);
    bytes_sent_ += static_cast<std::int64_t>(send[k].size() * sizeof(double));
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
#endif
}

std::string Communicator::broadcast_from_0(const std::string& text) const {
  DUSTDEM_MPI_OR(text)
#if defined(DUSTDEM_HAVE_MPI)
  long long n = rank_ == 0 ? static_cast<long long>(text.size()) : 0;
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  std::string out = rank_ == 0 ? text : std::string(static_cast<std::size_t>(n), '\0');
  MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  if (rank_ == 0) bytes_sent_ += n * (size_ - 1);
  return out;
#endif
}

void Communicator::barrier() const {
#if defined(DUSTDEM_HAVE_MPI)
  if (mpi_) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

}  // namespace dustdem
