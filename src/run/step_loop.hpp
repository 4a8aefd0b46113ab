#pragma once
// The run's loop (`talus run`): steps from one observer's step to the next until the protocol
// ends the run, a physics fault stops it, or Ctrl-C / SIGTERM asks (then within a slice of
// steps, a quarter of a second, with a checkpoint). Everything it does beside stepping is an
// observer (run/step_observer.hpp).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "run/checkpoint.hpp"
#include "run/report.hpp"
#include "run/step_observer.hpp"
#include "run/thread_governor.hpp"

namespace talus {

class FrameWriter;
class Camera;

/// How the loop advances the run. One process: its Simulation itself. Over many ranks
/// (run/ranks_run.cpp) rank 0 drives every rank's part of the run, and the loop's Simulation is
/// a copy of the whole state (one process's) that `sync` brings up to date before an observer
/// reads it; what an observer changes in it (the schedules' origin at a release) goes back to
/// the ranks through `mirror`.
class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual void step(Simulation& sim, std::uint64_t n);
  virtual std::uint64_t steps(const Simulation& sim) const;
  /// `full`: with every contact candidate and spring, for a checkpoint; else what the other
  /// observers read (particles, bodies, touching contacts).
  virtual void sync(Simulation&, bool /*full*/) {}
  virtual void mirror(const Simulation&) {}
};

/// What the loop reads and writes, and what a checkpoint holds.
struct RunContext {
  const Scenario& sc;
  Simulation& sim;
  RunProtocol& protocol;
  FrameWriter& frames;
  Camera& camera;
  Log& log;
  std::filesystem::path out;
  CheckpointMeta meta;         ///< version, scenario, overrides; step, time and wall time filled per checkpoint
  double wall_before_s = 0.0;  ///< stepping time of the run before this process (resumed)
  std::uint64_t checkpoints = 0;
  std::string last_checkpoint;
  double checkpoint_write_s = 0.0, checkpoint_bytes = 0.0;
  double last_log_flush_s = 0.0;

  /// A checkpoint of the state now: the Simulation's, then each stateful observer's in the
  /// checkpoint format's order (the protocol, the frames, the camera), then run.log.
  void checkpoint(double wall_s);
  /// A checkpoint's payload into this context's freshly built objects.
  void load(const std::string& payload, const std::string& file);
  /// run.log as it stands, so that a run killed outright still leaves it (at most every 5 s).
  void flush_log(double wall_s, bool now = false);
};

/// Steps to the end: sets end.end_reason, wall_s and the thread counts; returns the exit code.
/// `resumed`: the state came from a checkpoint (no start, no frame 0).
int step_to_end(RunContext& c, bool tty, RunEnd& end, bool resumed, ThreadGovernor& governor, Stepper& stepper);

}  // namespace talus
