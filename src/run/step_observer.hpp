#pragma once
// Per-step work beside the physics (ARCHITECTURE.md, "How to add a per-frame output"): an
// observer says at which step it next needs the state and what it does then, how it answers
// the run's events (the release, the end), and how it saves itself in a checkpoint. The run's
// loop (run/step_loop.cpp) steps to the earliest step any observer needs, then lets each that
// is due act, in the order they were given. Snapshots (FrameWriter), the camera, the run
// protocol, signals, checkpoints, the thread governor and the progress line are observers.
// Observers read the state; none changes a bit of it (ARCHITECTURE.md, "Determinism").
#include <cstdint>
#include <limits>

namespace talus {

class Simulation;
class ArchiveOut;  // io/archive.hpp
class ArchiveIn;

/// What an observer's act() saw, for the loop to pass on.
enum class StepEvent { kNone, kReleased, kEnded, kInterrupted };

class StepObserver {
 public:
  static constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();
  virtual ~StepObserver() = default;
  /// The first step after `step` at which it must act (kNever: none it knows of now).
  virtual std::uint64_t next_step(std::uint64_t step) const = 0;
  /// Whether it must act now, at `step` (`wall_s` into this process's stepping): by default
  /// when next_step(step - 1) is this step.
  virtual bool due(std::uint64_t step, double /*wall_s*/) const { return step > 0 && next_step(step - 1) == step; }
  /// Whether wall-clock time (or a signal) makes it due before its next step: the loop then
  /// stops stepping at the end of the current slice.
  virtual bool wall_due(double /*wall_s*/) const { return false; }
  /// At a step it is due (or wall_due): what it does. Returns what it saw.
  virtual StepEvent act(Simulation& sim, double wall_s) = 0;
  /// A flume's release (the gate opens) at `release_time_s`.
  virtual void on_release(const Simulation& /*sim*/, double /*release_time_s*/) {}
  /// This process stops stepping (the end, an interrupt, a fault is not one): a last frame.
  virtual void on_stop(const Simulation& /*sim*/) {}
  /// After every slice of steps (a fraction of a second of wall time): wall-clock work.
  virtual void after_slice(const Simulation& /*sim*/, double /*wall_s*/) {}
  /// Its state for a checkpoint, written and read back in the same order (io/archive.hpp).
  virtual void save(ArchiveOut& /*ar*/) {}
  virtual void load(ArchiveIn& /*ar*/) {}
};

}  // namespace talus
