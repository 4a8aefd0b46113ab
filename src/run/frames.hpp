#pragma once
// The run's snapshots: per frame a particles, a walls, (with clumps) a clumps and (with
// output.contact_forces) a forces .vtp file,
// and the .pvd time series that ParaView opens, every file written atomically. Times in the
// .pvd files count from the time origin (a flume's release: negative while settling).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "engine/simulation.hpp"
#include "io/archive.hpp"
#include "io/vtk.hpp"
#include "run/step_observer.hpp"

namespace talus {

class FrameWriter : public StepObserver {
 public:
  /// A frame every `frame_steps` and at `total_steps` (the end of a fixed run); `forces`: also
  /// each frame's contact forces as force-chain lines (forces_*.vtp).
  FrameWriter(std::filesystem::path out, bool enabled, bool forces, std::uint64_t frame_steps, std::uint64_t total_steps)
      : out_(std::move(out)), enabled_(enabled), forces_(forces), frame_steps_(frame_steps), total_steps_(total_steps) {}
  /// A frame of the current state, unless one was written at this step already.
  void write(const Simulation& sim);
  /// From now on the .pvd times count from t_s.
  void set_time_origin(double t_s) { origin_s_ = t_s; }
  /// The series so far, for a checkpoint (run/checkpoint.hpp).
  template <class Ar>
  void transfer(Ar& ar) {
    ar(origin_s_), ar(last_step_), ar(particles_), ar(walls_), ar(clumps_), ar(forces_series_);
  }

  // As an observer: a frame every frame_steps and at the end; at the release the time origin
  // moves there and a frame is written; a run that stops writes its last state.
  std::uint64_t next_step(std::uint64_t step) const override { return step + frame_steps_ - step % frame_steps_; }
  bool due(std::uint64_t step, double /*wall_s*/) const override {
    return step % frame_steps_ == 0 || step == total_steps_;
  }
  StepEvent act(Simulation& sim, double /*wall_s*/) override {
    write(sim);
    return StepEvent::kNone;
  }
  void on_release(const Simulation& sim, double release_time_s) override {
    set_time_origin(release_time_s);
    write(sim);
  }
  void on_stop(const Simulation& sim) override { write(sim); }
  void save(ArchiveOut& ar) override { transfer(ar); }
  void load(ArchiveIn& ar) override { transfer(ar); }

 private:
  void series(const char* name, const std::vector<PvdEntry>& entries) const;

  std::filesystem::path out_;
  bool enabled_, forces_;
  std::uint64_t frame_steps_, total_steps_;
  double origin_s_ = 0.0;
  std::uint64_t last_step_ = ~std::uint64_t{0};
  std::vector<PvdEntry> particles_, walls_, clumps_, forces_series_;
};

}  // namespace talus
