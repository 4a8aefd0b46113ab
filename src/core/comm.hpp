#pragma once
// The ranks of one run (MPI domain decomposition, engine/decomposition.hpp): the few collective
// operations the engine needs, on bytes and on exact quantities only (max, min, or, integer
// sums), so that no floating-point sum ever depends on the number of ranks. Only comm.cpp sees
// mpi.h; without MPI (or outside mpirun) a Comm is one rank and every operation is the
// identity.
#include <cstdint>
#include <string>
#include <vector>

namespace talus {

/// MPI for the life of the process that creates it (MPI_Init with threads funnelled through
/// the calling one; MPI_Finalize at its end). Nothing happens when this talus has no MPI.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  /// Whether this talus was built with MPI.
  static bool available();
  /// Whether MPI is initialised (a session exists, or the study's ranks made one).
  static bool active();
};

class Comm {
 public:
  /// One rank: every collective returns its input.
  Comm() = default;
  /// Every rank of the job (MPI_COMM_WORLD); one rank when MPI is not active.
  static Comm world();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool serial() const { return size_ == 1; }

  /// Element-wise over all ranks, in place (exact: no rounding depends on the ranks).
  void max(double* v, int n) const;
  void min(double* v, int n) const;
  void max(std::int64_t* v, int n) const;
  void min(std::int64_t* v, int n) const;
  void sum(std::uint64_t* v, int n) const;
  double max(double v) const { max(&v, 1); return v; }
  bool any(bool v) const;
  std::uint64_t sum(std::uint64_t v) const { sum(&v, 1); return v; }

  /// Every rank's bytes, in rank order.
  std::vector<std::string> allgather(const std::string& mine) const;
  /// Every rank's bytes on rank 0, in rank order (empty elsewhere).
  std::vector<std::string> gather(const std::string& mine) const;
  /// The same into `all` (rank q's bytes from begin[q] to begin[q + 1]), both reused.
  void gather(const std::string& mine, std::string& all, std::vector<std::size_t>& begin) const;
  /// Rank 0's bytes on every rank.
  std::string broadcast(std::string bytes) const;
  /// The ranks of the same `color`, as a Comm of their own (ranks in the order of this one's).
  Comm split(int color) const;
  /// send[q] goes to rank q; `recv` gets what every rank sent this one, rank q's from
  /// recv_begin[q] to recv_begin[q + 1] (both reused from call to call, keeping their capacity).
  void alltoall(const std::vector<std::string>& send, std::string& recv, std::vector<std::size_t>& recv_begin) const;
  /// Point to point with the ranks whose counts are not zero: send[q] (doubles) to q,
  /// recv[q] (already sized to what q sends) from q.
  void exchange(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& recv) const;
  /// Stops every rank of the job (a rank that cannot go on and cannot tell the others).
  [[noreturn]] void abort(const std::string& why) const;

 private:
  int rank_ = 0, size_ = 1;
  int handle_ = 0;  // the MPI communicator as its Fortran handle (0: MPI_COMM_WORLD)
};

}  // namespace talus
