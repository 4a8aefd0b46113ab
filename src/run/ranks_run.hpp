#pragma once
// `mpirun -np N talus run SCENARIO`: one run over N ranks (engine/decomposition.hpp). Rank 0
// runs the loop, its observers and every file, as one process would, on a copy of the whole
// state (gathered when an observer reads it); it drives the other ranks, which only step
// their part of the run and take part in the gathering, by short commands.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/comm.hpp"
#include "run/step_loop.hpp"

namespace talus {

class Simulation;
struct Decomposition;

/// Where one rank's wall time went besides its own passes.
struct RankTimes {
  double build_s = 0.0;  ///< in neighbour builds (their exchanges included)
  double wait_s = 0.0;   ///< at the steps' reductions and ghost exchanges
};

/// A rank that stops answering without dying (stopped, swapping, a machine cut off that the
/// launcher does not see) would leave every other rank waiting in a collective for ever: each
/// rank's watchdog thread ends the process when the run has made no progress for `timeout_s`
/// (`TALUS_RANK_TIMEOUT_S`, default 600 s), after `on_timeout` (rank 0: the reason in run.log);
/// the launcher then stops the other ranks.
class RankWatchdog {
 public:
  RankWatchdog(int rank, double timeout_s, std::function<void(const std::string&)> on_timeout);
  ~RankWatchdog();
  RankWatchdog(const RankWatchdog&) = delete;
  RankWatchdog& operator=(const RankWatchdog&) = delete;
  /// Progress: called between slices of steps and around every command; the wait counts from
  /// the last beat.
  void beat();
  /// Not waiting for other ranks until the next beat (rank 0 between its slices: its observers
  /// and files, however long they take).
  void rest();
  static constexpr double kDefaultTimeoutS = 600.0;
  /// TALUS_RANK_TIMEOUT_S, or the default (and what to warn of, for a value that is not a
  /// positive number of seconds).
  static double timeout_from_env(std::string* warning = nullptr);

 private:
  void watch();
  int rank_;
  double timeout_s_;
  std::function<void(const std::string&)> on_timeout_;
  std::atomic<double> last_s_;
  std::atomic<bool> armed_{true};
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

/// Rank 0's stepper: its own part of the decomposed run (`ranks`) and the commands to the rest.
class RanksStepper : public Stepper {
 public:
  RanksStepper(const Comm& comm, Simulation& ranks, RankWatchdog* watchdog = nullptr);
  void step(Simulation& whole, std::uint64_t n) override;
  std::uint64_t steps(const Simulation& whole) const override;
  void sync(Simulation& whole, bool full) override;
  void mirror(const Simulation& whole) override;
  /// The other ranks stop with this exit code; each rank's times, in rank order.
  std::vector<RankTimes> finish(int rc);
  const Decomposition& decomposition() const;

 private:
  Comm comm_;
  Simulation& ranks_;
  RankWatchdog* watchdog_;
  bool stale_ = true, full_ = false;  // whether `whole` is the state now, and all of it
  double origin_s_;
};

/// A rank other than 0: steps its part of `sim` (already decomposed) as rank 0 says, until it
/// says stop; returns the run's exit code.
int follow_rank0(const Comm& comm, Simulation& sim, RankWatchdog* watchdog = nullptr);

}  // namespace talus
