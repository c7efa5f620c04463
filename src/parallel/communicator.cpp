#include "parallel/communicator.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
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

// DUSTDEM_MPI_MESSAGE_BYTES lowers the piece size so that the tests send everything in many
// small pieces.
std::size_t message_limit_from_environment(int rank) {
  const char* text = std::getenv("DUSTDEM_MPI_MESSAGE_BYTES");
  if (text == nullptr) return Communicator::kMaxMessageBytes;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || text[0] == '-' || v < 16 || v > Communicator::kMaxMessageBytes) {
    std::fprintf(stderr, "rank %d: DUSTDEM_MPI_MESSAGE_BYTES = '%s': expected a whole number of bytes from 16 to %zu\n", rank, text,
                 Communicator::kMaxMessageBytes);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  return static_cast<std::size_t>(v);
}

// [begin, end) of piece `k` when n items go in pieces of at most `piece` items.
std::size_t piece_begin(std::size_t n, std::size_t piece, std::size_t k) { return std::min(n, k * piece); }
std::size_t pieces(std::size_t n, std::size_t piece) { return (n + piece - 1) / piece; }
// f(begin, end) for each piece of n items (nothing for n = 0).
template <class F>
void for_each_piece(std::size_t n, std::size_t piece, F f) {
  for (std::size_t k = 0; k < pieces(n, piece); ++k) f(piece_begin(n, piece, k), piece_begin(n, piece, k + 1));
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
      // Rank 0's piece size for all: ranks that took different sizes would make different
      // numbers of calls (an environment not passed to every node).
      unsigned long long bytes = message_limit_from_environment(w.rank_);
      MPI_Bcast(&bytes, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
      w.message_bytes_ = static_cast<std::size_t>(bytes);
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

std::vector<std::int64_t> Communicator::sum(const std::vector<std::int64_t>& mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  std::vector<std::int64_t> out(mine.size());
  for_each_piece(mine.size(), message_bytes_ / sizeof(std::int64_t), [&](std::size_t b, std::size_t e) {
    MPI_Allreduce(mine.data() + b, out.data() + b, static_cast<int>(e - b), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  });
  return out;
#endif
}

namespace {
#if defined(DUSTDEM_HAVE_MPI)
// Every rank's values concatenated in rank order, on every rank (to_all) or on rank 0.
// In rounds: in each, every rank sends at most `piece` values, so that one round's counts and
// offsets stay far below MPI's int limit whatever the ranks hold (the rounds are the same on
// every rank: they follow from the all-gathered counts).
template <class T>
std::vector<T> gather_in_rounds(const std::vector<T>& mine, MPI_Datatype type, bool to_all, int rank, int size,
                                std::size_t message_bytes, std::int64_t& sent) {
  const auto R = static_cast<std::size_t>(size);
  const std::int64_t n = static_cast<std::int64_t>(mine.size());
  std::vector<std::int64_t> counts(R);
  MPI_Allgather(&n, 1, MPI_INT64_T, counts.data(), 1, MPI_INT64_T, MPI_COMM_WORLD);
  std::vector<std::size_t> offsets(R + 1, 0);
  for (std::size_t r = 0; r < R; ++r) offsets[r + 1] = offsets[r] + static_cast<std::size_t>(counts[r]);
  const std::size_t piece = std::max<std::size_t>(1, message_bytes / sizeof(T) / R);
  const std::size_t rounds = pieces(static_cast<std::size_t>(*std::max_element(counts.begin(), counts.end())), piece);
  const bool receives = to_all || rank == 0;
  std::vector<T> all(receives ? offsets[R] : 0);
  std::vector<T> round;
  std::vector<int> round_counts(R), round_offsets(R);
  for (std::size_t k = 0; k < rounds; ++k) {
    int total = 0;
    for (std::size_t r = 0; r < R; ++r) {
      const auto n_r = static_cast<std::size_t>(counts[r]);
      round_counts[r] = static_cast<int>(piece_begin(n_r, piece, k + 1) - piece_begin(n_r, piece, k));
      round_offsets[r] = total;
      total += round_counts[r];
    }
    if (receives) round.resize(static_cast<std::size_t>(total));
    const T* send = mine.data() + piece_begin(mine.size(), piece, k);
    const int n_send = round_counts[static_cast<std::size_t>(rank)];
    if (to_all)
      MPI_Allgatherv(send, n_send, type, round.data(), round_counts.data(), round_offsets.data(), type, MPI_COMM_WORLD);
    else
      MPI_Gatherv(send, n_send, type, round.data(), round_counts.data(), round_offsets.data(), type, 0, MPI_COMM_WORLD);
    if (receives)
      for (std::size_t r = 0; r < R; ++r)
        std::copy_n(round.begin() + round_offsets[r], round_counts[r],
                    all.begin() + static_cast<std::ptrdiff_t>(offsets[r] + piece_begin(static_cast<std::size_t>(counts[r]), piece, k)));
  }
  if (to_all) sent += static_cast<std::int64_t>(mine.size() * sizeof(T)) * (size - 1);
  else if (rank != 0) sent += static_cast<std::int64_t>(mine.size() * sizeof(T));
  return all;
}

// Point to point, `n` bytes in pieces of at most `message_bytes` (messages between one pair
// with one tag arrive in the order sent; each operation has its own tag). The requests are
// appended to `requests`.
enum Tag : int { kExchangeTag = 7, kAllToAllTag = 8 };
void post_send(const char* data, std::size_t n, int to, Tag tag, std::size_t message_bytes, std::vector<MPI_Request>& requests) {
  for_each_piece(n, message_bytes, [&](std::size_t b, std::size_t e) {
    requests.emplace_back();
    MPI_Isend(data + b, static_cast<int>(e - b), MPI_BYTE, to, tag, MPI_COMM_WORLD, &requests.back());
  });
}
void post_receive(char* data, std::size_t n, int from, Tag tag, std::size_t message_bytes, std::vector<MPI_Request>& requests) {
  for_each_piece(n, message_bytes, [&](std::size_t b, std::size_t e) {
    requests.emplace_back();
    MPI_Irecv(data + b, static_cast<int>(e - b), MPI_BYTE, from, tag, MPI_COMM_WORLD, &requests.back());
  });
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
  return gather_in_rounds(mine, MPI_DOUBLE, false, rank_, size_, message_bytes_, bytes_sent_);
#endif
}

std::vector<std::int64_t> Communicator::gather_to_0(const std::vector<std::int64_t>& mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  return gather_in_rounds(mine, MPI_INT64_T, false, rank_, size_, message_bytes_, bytes_sent_);
#endif
}

std::vector<double> Communicator::all_gather(const std::vector<double>& mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  return gather_in_rounds(mine, MPI_DOUBLE, true, rank_, size_, message_bytes_, bytes_sent_);
#endif
}

std::vector<std::int64_t> Communicator::all_gather(const std::vector<std::int64_t>& mine) const {
  DUSTDEM_MPI_OR(mine)
#if defined(DUSTDEM_HAVE_MPI)
  return gather_in_rounds(mine, MPI_INT64_T, true, rank_, size_, message_bytes_, bytes_sent_);
#endif
}

std::vector<std::vector<char>> Communicator::all_to_all(const std::vector<std::vector<char>>& send) const {
  if (static_cast<int>(send.size()) != size_) throw std::logic_error("all_to_all: one buffer per rank");
  DUSTDEM_MPI_OR(send)
#if defined(DUSTDEM_HAVE_MPI)
  const auto R = static_cast<std::size_t>(size_), me = static_cast<std::size_t>(rank_);
  std::vector<std::int64_t> scount(R), rcount(R);
  for (std::size_t r = 0; r < R; ++r) scount[r] = static_cast<std::int64_t>(send[r].size());
  MPI_Alltoall(scount.data(), 1, MPI_INT64_T, rcount.data(), 1, MPI_INT64_T, MPI_COMM_WORLD);
  std::vector<std::vector<char>> recv(R);
  std::vector<MPI_Request> requests;
  for (std::size_t r = 0; r < R; ++r) {
    if (r == me) continue;
    recv[r].resize(static_cast<std::size_t>(rcount[r]));
    post_receive(recv[r].data(), recv[r].size(), static_cast<int>(r), kAllToAllTag, message_bytes_, requests);
  }
  for (std::size_t r = 0; r < R; ++r) {
    if (r == me) continue;
    post_send(send[r].data(), send[r].size(), static_cast<int>(r), kAllToAllTag, message_bytes_, requests);
    bytes_sent_ += scount[r];
  }
  recv[me] = send[me];
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  return recv;
#endif
}

void Communicator::exchange([[maybe_unused]] const std::vector<int>& partners, [[maybe_unused]] const std::vector<std::vector<double>>& send,
                            [[maybe_unused]] std::vector<std::vector<double>>& recv) const {
  if (!mpi_) return;
#if defined(DUSTDEM_HAVE_MPI)
  const Timer timer{seconds_};
  std::vector<MPI_Request> requests;
  for (std::size_t k = 0; k < partners.size(); ++k)
    post_receive(reinterpret_cast<char*>(recv[k].data()), recv[k].size() * sizeof(double), partners[k], kExchangeTag, message_bytes_,
                 requests);
  for (std::size_t k = 0; k < partners.size(); ++k) {
    post_send(reinterpret_cast<const char*>(send[k].data()), send[k].size() * sizeof(double), partners[k], kExchangeTag, message_bytes_,
              requests);
    bytes_sent_ += static_cast<std::int64_t>(send[k].size() * sizeof(double));
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
#endif
}

std::string Communicator::broadcast_from_0(const std::string& text) const {
  DUSTDEM_MPI_OR(text)
#if defined(DUSTDEM_HAVE_MPI)
  long long n = rank_ == 0 ? static_cast<long long>(text.size()) : 0;
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  std::string out = rank_ == 0 ? text : std::string(static_cast<std::size_t>(n), '\0');
  for_each_piece(static_cast<std::size_t>(n), message_bytes_, [&](std::size_t b, std::size_t e) {
    MPI_Bcast(out.data() + b, static_cast<int>(e - b), MPI_CHAR, 0, MPI_COMM_WORLD);
  });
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
