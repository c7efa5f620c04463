#pragma once
// The ranks of one run, and the few collective operations the domain decomposition needs.
// Without MPI (a build without it, or a binary started without mpirun) there is one rank and
// every operation is the identity, so the engine has one code path.
//
// MPI is initialised only when the process was started by mpirun (its environment says so):
// a plain `dustdem …` never pays MPI's start-up (0.6 s here) and never needs an MPI runtime.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dustdem {

class Communicator {
 public:
  // The world of this process: MPI_COMM_WORLD under mpirun, else one rank.
  static Communicator& world();
  // Finalises MPI if it was initialised (call once at exit).
  static void finalize();
  // Stops every rank (MPI_Abort) after `message` was printed by the caller.
  [[noreturn]] static void abort_all(int code);

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }

  bool any(bool mine) const;
  double max(double mine) const;
  double sum(double mine) const;  // rank order: deterministic for a given rank count
  std::int64_t sum(std::int64_t mine) const;
  // Element by element over the ranks (integers: exact in any order).
  std::vector<std::int64_t> sum(const std::vector<std::int64_t>& mine) const;
  // Element by element, the sum over the ranks taken in rank order (deterministic for a
  // given rank count; every rank gets it).
  std::vector<double> sum_in_rank_order(const std::vector<double>& mine) const;
  // Every rank's values, concatenated in rank order.
  std::vector<double> all_gather(const std::vector<double>& mine) const;
  std::vector<std::int64_t> all_gather(const std::vector<std::int64_t>& mine) const;
  // Every rank's values, concatenated in rank order, on rank 0 only (empty elsewhere).
  std::vector<double> gather_to_0(const std::vector<double>& mine) const;
  std::vector<std::int64_t> gather_to_0(const std::vector<std::int64_t>& mine) const;
  // send[r]: bytes for rank r; returns recv[r]: bytes from rank r.
  std::vector<std::vector<char>> all_to_all(const std::vector<std::vector<char>>& send) const;
  // Bytes between ranks that exchange only with a known set of partners (the ghost update):
  // send[k] to partners[k], recv[k] from partners[k] (sizes known to both sides).
  void exchange(const std::vector<int>& partners, const std::vector<std::vector<double>>& send,
                std::vector<std::vector<double>>& recv) const;
  void barrier() const;
  // Rank 0's text on every rank (the others pass anything).
  std::string broadcast_from_0(const std::string& text) const;

  // The largest message handed to MPI at once, in bytes. MPI counts are int: one message, or
  // the offsets of one collective, past 2^31 elements would overflow (the first
  // redistribution of a 2^24-particle state on 2 ranks sends ~4 GB per rank), so larger
  // transfers go in pieces (DUSTDEM_MPI_MESSAGE_BYTES in the environment of rank 0 sets a
  // smaller piece for every rank).
  static constexpr std::size_t kMaxMessageBytes = std::size_t{1} << 30;

  // Bytes this rank has sent (for the scaling benchmarks).
  std::int64_t bytes_sent() const { return bytes_sent_; }
  double seconds_in_communication() const { return seconds_; }

 private:
  Communicator() = default;
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
  std::size_t message_bytes_ = kMaxMessageBytes;
  mutable std::int64_t bytes_sent_ = 0;
  mutable double seconds_ = 0;
};

}  // namespace dustdem
