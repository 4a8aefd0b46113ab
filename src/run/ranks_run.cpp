// Rank 0's commands and the other ranks' answers (ranks_run.hpp). A command is a kind and a
// number, broadcast from rank 0; every rank then does the same collective part of the run.
#include "run/ranks_run.hpp"

#include <cstdio>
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

RanksStepper::RanksStepper(const Comm& comm, Simulation& ranks)
    : comm_(comm), ranks_(ranks), origin_s_(ranks.schedule_origin()) {}

void RanksStepper::step(Simulation&, std::uint64_t n) {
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
  send(comm_, {Command::kStop, static_cast<std::uint64_t>(rc), 0.0});
  return gather_times(comm_, *ranks_.decomposition());
}

const Decomposition& RanksStepper::decomposition() const { return *ranks_.decomposition(); }

int follow_rank0(const Comm& comm, Simulation& sim) {
  for (;;) {
    const Message m = receive(comm);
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
