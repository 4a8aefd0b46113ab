#include "study/ranks.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "io/archive.hpp"

#ifdef TALUS_HAVE_MPI
#include <mpi.h>
#endif

namespace talus {
namespace {

int env_int(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : 0;
}

}  // namespace

bool StudyRanks::launched_by_mpi() {
  if (env_int("OMPI_COMM_WORLD_SIZE") > 1 || env_int("PMI_SIZE") > 1) return true;
  return std::getenv("PMIX_RANK") && env_int("SLURM_NTASKS") > 1;
}

std::string StudyRanks::host() const {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

#ifndef TALUS_HAVE_MPI

bool StudyRanks::available() { return false; }
StudyRanks::StudyRanks() {
  throw std::runtime_error("this talus was built without MPI: install libopenmpi-dev and build again (tools/setup.sh)");
}
StudyRanks::~StudyRanks() = default;
bool StudyRanks::all(bool ok) { return ok; }
std::uint64_t StudyRanks::broadcast(std::uint64_t v) { return v; }
std::optional<std::uint64_t> StudyRanks::request_run() { return std::nullopt; }
void StudyRanks::send_report(const RunReport&) {}
void StudyRanks::send_finished() {}
StudyRanks::Incoming StudyRanks::poll() { return {}; }
void StudyRanks::assign(int, std::optional<std::uint64_t>) {}

#else

namespace {

enum Tag : int { kTagRequest = 1, kTagAssign = 2, kTagReport = 3, kTagFinished = 4 };

// MPI's blocking calls spin on a core; these sleep between tests, a few milliseconds late at most.
void wait_sleeping(MPI_Request& req) {
  for (int done = 0;;) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void send_bytes(const std::string& data, int to, int tag) {
  MPI_Request req;
  MPI_Issend(data.data(), static_cast<int>(data.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD, &req);
  wait_sleeping(req);
}

}  // namespace

bool StudyRanks::available() { return true; }

StudyRanks::StudyRanks() {
  int init = 0;
  MPI_Initialized(&init);
  if (!init) MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
  MPI_Comm_rank(local, &local_rank_);
  MPI_Comm_size(local, &local_size_);
  MPI_Comm_free(&local);
}

StudyRanks::~StudyRanks() {
  // Ranks end at different times; a barrier that sleeps keeps an idle rank off the cores.
  MPI_Request req;
  MPI_Ibarrier(MPI_COMM_WORLD, &req);
  wait_sleeping(req);
  MPI_Finalize();
}

bool StudyRanks::all(bool ok) {
  int in = ok ? 1 : 0, out = 0;
  MPI_Request req;
  MPI_Iallreduce(&in, &out, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD, &req);
  wait_sleeping(req);
  return out == 1;
}

std::uint64_t StudyRanks::broadcast(std::uint64_t v) {
  MPI_Request req;
  MPI_Ibcast(&v, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD, &req);
  wait_sleeping(req);
  return v;
}

std::optional<std::uint64_t> StudyRanks::request_run() {
  send_bytes({}, 0, kTagRequest);
  std::int64_t k = -1;
  MPI_Request req;
  MPI_Irecv(&k, 1, MPI_INT64_T, 0, kTagAssign, MPI_COMM_WORLD, &req);
  wait_sleeping(req);
  if (k < 0) return std::nullopt;
  return static_cast<std::uint64_t>(k);
}

void StudyRanks::send_report(const RunReport& r) {
  ArchiveOut ar;
  ar(r);
  send_bytes(ar.data(), 0, kTagReport);
}

void StudyRanks::send_finished() { send_bytes({}, 0, kTagFinished); }

StudyRanks::Incoming StudyRanks::poll() {
  Incoming in;
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return in;
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::string data(static_cast<std::size_t>(n), '\0');
  MPI_Recv(data.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  in.from = st.MPI_SOURCE;
  if (st.MPI_TAG == kTagRequest) in.kind = Incoming::kRequest;
  if (st.MPI_TAG == kTagFinished) in.kind = Incoming::kFinished;
  if (st.MPI_TAG == kTagReport) {
    in.kind = Incoming::kReport;
    ArchiveIn ar(data, "a run's report from rank " + std::to_string(st.MPI_SOURCE));
    ar(in.report);
  }
  return in;
}

void StudyRanks::assign(int to, std::optional<std::uint64_t> run) {
  const std::int64_t k = run ? static_cast<std::int64_t>(*run) : -1;
  MPI_Request req;
  MPI_Isend(&k, 1, MPI_INT64_T, to, kTagAssign, MPI_COMM_WORLD, &req);
  wait_sleeping(req);
}

#endif

}  // namespace talus
