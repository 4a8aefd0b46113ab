// Rank 0's commands and the other ranks' answers (ranks_run.hpp). A command is a kind and a
// number, broadcast from rank 0; every rank then does the same collective part of the run.
#include "run/ranks_run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "engine/decomposition.hpp"
#include "engine/simulation.hpp"
#include "io/archive.hpp"

namespace talus {
namespace {

enum class Command : std::uint8_t { kStep, kSync, kSyncFull, kOrigin, kStop };

struct Message {
  Command command;
  std::uint64_t n;
  double x;
};

void send(const Comm& comm, Message m) {
  std::string bytes(sizeof m, '\0');
  std::memcpy(bytes.data(), &m, sizeof m);
  comm.broadcast(bytes);
}

Message receive(const Comm& comm) {
  const std::string bytes = comm.broadcast({});
  Message m{};
  if (bytes.size() != sizeof m) throw std::runtime_error("a command from rank 0 of the wrong size");
  std::memcpy(&m, bytes.data(), sizeof m);
  return m;
}

}  // namespace

namespace {
double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

RankWatchdog::RankWatchdog(int rank, double timeout_s, std::function<void(const std::string&)> on_timeout)
    : rank_(rank), timeout_s_(timeout_s), on_timeout_(std::move(on_timeout)), last_s_(now_s()), thread_([this] { watch(); }) {}

RankWatchdog::~RankWatchdog() {
  {
    std::lock_guard<std::mutex> l(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void RankWatchdog::beat() {
  last_s_.store(now_s(), std::memory_order_relaxed);
  armed_.store(true, std::memory_order_relaxed);
}

void RankWatchdog::rest() { armed_.store(false, std::memory_order_relaxed); }

double RankWatchdog::timeout_from_env(std::string* warning) {
  const char* v = std::getenv("TALUS_RANK_TIMEOUT_S");
  if (!v || !*v) return kDefaultTimeoutS;
  char* end = nullptr;
  const double t = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(t > 0.0) || !std::isfinite(t)) {
    if (warning)
      *warning = fmt::format("warning: TALUS_RANK_TIMEOUT_S = '{}' is not a number of seconds > 0: the ranks wait {:.0f} s",
                             v, kDefaultTimeoutS);
    return kDefaultTimeoutS;
  }
  return t;
}

void RankWatchdog::watch() {
  std::unique_lock<std::mutex> l(m_);
  while (!stop_) {
    cv_.wait_for(l, std::chrono::milliseconds(200));
    if (stop_) return;
    const double idle = now_s() - last_s_.load(std::memory_order_relaxed);
    if (!armed_.load(std::memory_order_relaxed) || idle <= timeout_s_) continue;
    // The main thread waits in a collective that will not end: say why, and end this process
    // (from this thread only _Exit is safe); the launcher stops the others.
    const std::string why = fmt::format(
        "no progress for {:.0f} s: another rank stopped answering (stopped, swapping, or its machine cut off); the job "
        "is stopped. A checkpoint of the run, if one was written, resumes it (talus run --resume DIR, on any number of ranks); "
        "TALUS_RANK_TIMEOUT_S sets this wait",
        idle);
    if (on_timeout_) on_timeout_(why);
    std::fprintf(stderr, "talus: rank %d: %s\n", rank_, why.c_str());
    std::fflush(stderr);
    std::_Exit(kExitRuntimeError);
  }
}

namespace {
// Rank 0 waits for the other ranks from here to the end of the scope (however it ends).
class Waiting {
 public:
  explicit Waiting(RankWatchdog* w) : w_(w) {
    if (w_) w_->beat();
  }
  ~Waiting() {
    if (w_) w_->rest();
  }
  Waiting(const Waiting&) = delete;
  Waiting& operator=(const Waiting&) = delete;

 private:
  RankWatchdog* w_;
};
}  // namespace

RanksStepper::RanksStepper(const Comm& comm, Simulation& ranks, RankWatchdog* watchdog)
    : comm_(comm), ranks_(ranks), watchdog_(watchdog), origin_s_(ranks.schedule_origin()) {}

void RanksStepper::step(Simulation&, std::uint64_t n) {
  const Waiting waiting(watchdog_);
  send(comm_, {Command::kStep, n, 0.0});
  stale_ = true;
  try {
    ranks_.step(n);
  } catch (const PhysicsFault&) {
    throw;  // every rank throws it (a collective fault)
  } catch (const std::exception& e) {
    comm_.abort(std::string("rank 0 stopped within a step: ") + e.what());  // the others wait in a collective
  }
}

std::uint64_t RanksStepper::steps(const Simulation&) const { return ranks_.steps(); }

void RanksStepper::sync(Simulation& whole, bool full) {
  if (!stale_ && (full_ || !full)) return;
  const Waiting waiting(watchdog_);
  send(comm_, {full ? Command::kSyncFull : Command::kSync, 0, 0.0});
  if (full) {
    ArchiveOut ar;
    ranks_.save_state(ar);
    ArchiveIn in(ar.data(), "the ranks' state");
    whole.load_state(in);
  } else {
    ranks_.gather_observed_into(&whole);
  }
  stale_ = false, full_ = full;
}

void RanksStepper::mirror(const Simulation& whole) {
  const double t = whole.schedule_origin();
  if (t == origin_s_) return;  // +inf while a flume settles: equal to itself
  origin_s_ = t;
  const Waiting waiting(watchdog_);
  send(comm_, {Command::kOrigin, 0, t});
  ranks_.set_schedule_origin(t);
}

namespace {
// Each rank's time in builds and waiting, on rank 0, in rank order (after the stop).
std::vector<RankTimes> gather_times(const Comm& comm, const Decomposition& dd) {
  const RankTimes mine{dd.build_total_s, dd.wait_total_s + dd.wait_s};
  std::string b(sizeof mine, '\0');
  std::memcpy(b.data(), &mine, sizeof mine);
  std::vector<RankTimes> all;
  for (const std::string& m : comm.gather(b)) {
    RankTimes t{};
    if (m.size() == sizeof t) std::memcpy(&t, m.data(), sizeof t);
    all.push_back(t);
  }
  return all;
}
}  // namespace

std::vector<RankTimes> RanksStepper::finish(int rc) {
  const Waiting waiting(watchdog_);
  send(comm_, {Command::kStop, static_cast<std::uint64_t>(rc), 0.0});
  return gather_times(comm_, *ranks_.decomposition());
}

const Decomposition& RanksStepper::decomposition() const { return *ranks_.decomposition(); }

int follow_rank0(const Comm& comm, Simulation& sim, RankWatchdog* watchdog) {
  for (;;) {
    if (watchdog) watchdog->beat();
    const Message m = receive(comm);
    if (watchdog) watchdog->beat();
    try {
      switch (m.command) {
        case Command::kStep:
          try {
            sim.step(m.n);
          } catch (const PhysicsFault&) {
            // Thrown on every rank alike; rank 0 reports it.
          }
          break;
        case Command::kSync:
          sim.gather_observed_into(nullptr);
          break;
        case Command::kSyncFull: {
          ArchiveOut ar;
          sim.save_state(ar);
          break;
        }
        case Command::kOrigin:
          sim.set_schedule_origin(m.x);
          break;
        case Command::kStop:
          gather_times(comm, *sim.decomposition());
          return static_cast<int>(m.n);
      }
    } catch (const std::exception& e) {
      comm.abort(std::string("stopped: ") + e.what());  // rank 0 would wait for this rank forever
    }
  }
}

}  // namespace talus
