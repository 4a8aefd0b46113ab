// The run's ranks over MPI (comm.hpp); without TALUS_HAVE_MPI one rank.
#include "core/comm.hpp"

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#ifdef TALUS_HAVE_MPI
#include <mpi.h>
#endif

namespace talus {

#ifdef TALUS_HAVE_MPI

namespace {
bool g_session_owns = false;
int checked(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
  return rc;
}
}  // namespace

static MPI_Comm Comm_of(int handle) { return MPI_Comm_f2c(static_cast<MPI_Fint>(handle)); }

bool MpiSession::available() { return true; }
bool MpiSession::active() {
  int init = 0, fin = 0;
  MPI_Initialized(&init);
  MPI_Finalized(&fin);
  return init && !fin;
}
MpiSession::MpiSession() {
  int init = 0;
  MPI_Initialized(&init);
  if (init) return;
  int provided = 0;
  checked(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  g_session_owns = true;
}
MpiSession::~MpiSession() {
  if (!g_session_owns) return;
  int fin = 0;
  MPI_Finalized(&fin);
  if (!fin) MPI_Finalize();
  g_session_owns = false;
}

Comm Comm::world() {
  Comm c;
  if (!MpiSession::active()) return c;
  c.handle_ = static_cast<int>(MPI_Comm_c2f(MPI_COMM_WORLD));
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  return c;
}

Comm Comm::split(int color) const {
  Comm c;
  if (!MpiSession::active()) return c;
  MPI_Comm out;
  checked(MPI_Comm_split(Comm_of(handle_), color, rank_, &out), "comm_split");
  c.handle_ = static_cast<int>(MPI_Comm_c2f(out));
  MPI_Comm_rank(out, &c.rank_);
  MPI_Comm_size(out, &c.size_);
  return c;
}

std::vector<std::string> Comm::gather(const std::string& mine) const {
  if (serial()) return {mine};
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_) + 1, 0);
  checked(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, Comm_of(handle_)), "gather");
  for (int q = 0; q < size_; ++q) displs[q + 1] = displs[q] + counts[q];
  std::string all(rank_ == 0 ? static_cast<std::size_t>(displs[size_]) : 0, '\0');
  checked(MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, 0, Comm_of(handle_)), "gatherv");
  std::vector<std::string> out;
  if (rank_ != 0) return out;
  out.resize(static_cast<std::size_t>(size_));
  for (int q = 0; q < size_; ++q) out[q] = all.substr(static_cast<std::size_t>(displs[q]), static_cast<std::size_t>(counts[q]));
  return out;
}

void Comm::gather(const std::string& mine, std::string& all, std::vector<std::size_t>& begin) const {
  if (serial()) {
    all = mine;
    begin = {0, all.size()};
    return;
  }
  if (mine.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("a rank's part of the gathered state is over 2 GiB: run on more ranks");
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_) + 1, 0);
  checked(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, Comm_of(handle_)), "gather");
  for (int q = 0; q < size_; ++q) displs[q + 1] = displs[q] + counts[q];
  if (rank_ == 0) all.resize(static_cast<std::size_t>(displs[size_]));
  checked(MPI_Gatherv(mine.data(), n, MPI_BYTE, rank_ == 0 ? all.data() : nullptr, counts.data(), displs.data(), MPI_BYTE,
                      0, Comm_of(handle_)),
          "gatherv");
  begin.assign(displs.begin(), displs.end());
}

std::string Comm::broadcast(std::string bytes) const {
  if (serial()) return bytes;
  std::uint64_t n = bytes.size();
  checked(MPI_Bcast(&n, 1, MPI_UINT64_T, 0, Comm_of(handle_)), "bcast");
  bytes.resize(n);
  checked(MPI_Bcast(bytes.data(), static_cast<int>(n), MPI_BYTE, 0, Comm_of(handle_)), "bcast");
  return bytes;
}

void Comm::max(double* v, int n) const {
  if (!serial()) checked(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_MAX, Comm_of(handle_)), "allreduce");
}
void Comm::min(double* v, int n) const {
  if (!serial()) checked(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_MIN, Comm_of(handle_)), "allreduce");
}
void Comm::max(std::int64_t* v, int n) const {
  if (!serial()) checked(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_INT64_T, MPI_MAX, Comm_of(handle_)), "allreduce");
}
void Comm::min(std::int64_t* v, int n) const {
  if (!serial()) checked(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_INT64_T, MPI_MIN, Comm_of(handle_)), "allreduce");
}
void Comm::sum(std::uint64_t* v, int n) const {
  if (!serial()) checked(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_UINT64_T, MPI_SUM, Comm_of(handle_)), "allreduce");
}
bool Comm::any(bool v) const {
  if (serial()) return v;
  int x = v ? 1 : 0;
  checked(MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_INT, MPI_MAX, Comm_of(handle_)), "allreduce");
  return x != 0;
}

std::vector<std::string> Comm::allgather(const std::string& mine) const {
  if (serial()) return {mine};
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_) + 1, 0);
  checked(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, Comm_of(handle_)), "allgather");
  for (int q = 0; q < size_; ++q) displs[q + 1] = displs[q] + counts[q];
  std::string all(static_cast<std::size_t>(displs[size_]), '\0');
  checked(MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, Comm_of(handle_)),
          "allgatherv");
  std::vector<std::string> out(static_cast<std::size_t>(size_));
  for (int q = 0; q < size_; ++q) out[q] = all.substr(static_cast<std::size_t>(displs[q]), static_cast<std::size_t>(counts[q]));
  return out;
}

void Comm::alltoall(const std::vector<std::string>& send, std::string& recv, std::vector<std::size_t>& recv_begin) const {
  if (serial()) {
    recv = send.at(0);
    recv_begin = {0, recv.size()};
    return;
  }
  const auto n = static_cast<std::size_t>(size_);
  std::vector<int> scount(n), rcount(n), sdispl(n + 1, 0), rdispl(n + 1, 0);
  for (std::size_t q = 0; q < n; ++q) scount[q] = static_cast<int>(send[q].size());
  checked(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, Comm_of(handle_)), "alltoall");
  // One message per rank pair, each straight from its own buffer: no copy into one.
  std::vector<MPI_Request> reqs;
  reqs.reserve(2 * n);
  for (std::size_t q = 0; q < n; ++q) rdispl[q + 1] = rdispl[q] + rcount[q];
  recv.resize(static_cast<std::size_t>(rdispl[n]));
  recv_begin.assign(rdispl.begin(), rdispl.end());
  for (std::size_t q = 0; q < n; ++q)
    if (rcount[q] > 0) {
      reqs.emplace_back();
      checked(MPI_Irecv(recv.data() + rdispl[q], rcount[q], MPI_BYTE, static_cast<int>(q), 72, Comm_of(handle_), &reqs.back()),
              "irecv");
    }
  for (std::size_t q = 0; q < n; ++q)
    if (scount[q] > 0) {
      reqs.emplace_back();
      checked(MPI_Isend(send[q].data(), scount[q], MPI_BYTE, static_cast<int>(q), 72, Comm_of(handle_), &reqs.back()), "isend");
    }
  checked(MPI_Waitall(static_cast<int>(reqs.size()), reqs.data(), MPI_STATUSES_IGNORE), "waitall");
}

void Comm::exchange(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& recv) const {
  if (serial()) return;
  // Every step: the requests' storage is kept from call to call (no allocation per step).
  static thread_local std::vector<MPI_Request> reqs;
  reqs.clear();
  for (int q = 0; q < size_; ++q)
    if (!recv[q].empty()) {
      reqs.emplace_back();
      checked(MPI_Irecv(recv[q].data(), static_cast<int>(recv[q].size()), MPI_DOUBLE, q, 71, Comm_of(handle_), &reqs.back()),
              "irecv");
    }
  for (int q = 0; q < size_; ++q)
    if (!send[q].empty()) {
      reqs.emplace_back();
      checked(MPI_Isend(send[q].data(), static_cast<int>(send[q].size()), MPI_DOUBLE, q, 71, Comm_of(handle_), &reqs.back()),
              "isend");
    }
  checked(MPI_Waitall(static_cast<int>(reqs.size()), reqs.data(), MPI_STATUSES_IGNORE), "waitall");
}

void Comm::abort(const std::string& why) const {
  std::fprintf(stderr, "talus: rank %d: %s\n", rank_, why.c_str());
  std::fflush(stderr);
  if (!serial()) MPI_Abort(Comm_of(handle_), 1);
  std::abort();
}

#else

bool MpiSession::available() { return false; }
bool MpiSession::active() { return false; }
MpiSession::MpiSession() = default;
MpiSession::~MpiSession() = default;
Comm Comm::world() { return {}; }
void Comm::max(double*, int) const {}
void Comm::min(double*, int) const {}
void Comm::max(std::int64_t*, int) const {}
void Comm::min(std::int64_t*, int) const {}
void Comm::sum(std::uint64_t*, int) const {}
bool Comm::any(bool v) const { return v; }
std::vector<std::string> Comm::allgather(const std::string& mine) const { return {mine}; }
std::vector<std::string> Comm::gather(const std::string& mine) const { return {mine}; }
void Comm::gather(const std::string& mine, std::string& all, std::vector<std::size_t>& begin) const {
  all = mine;
  begin = {0, all.size()};
}
std::string Comm::broadcast(std::string bytes) const { return bytes; }
Comm Comm::split(int) const { return {}; }
void Comm::alltoall(const std::vector<std::string>& send, std::string& recv, std::vector<std::size_t>& recv_begin) const {
  recv = send.at(0);
  recv_begin = {0, recv.size()};
}
void Comm::exchange(const std::vector<std::vector<double>>&, std::vector<std::vector<double>>&) const {}
void Comm::abort(const std::string& why) const {
  std::fprintf(stderr, "talus: %s\n", why.c_str());
  std::abort();
}

#endif

}  // namespace talus
