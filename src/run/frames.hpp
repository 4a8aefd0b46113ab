#pragma once
// The run's snapshots: per frame a particles, a walls, (with clumps) a clumps and (with
// output.contact_forces) a forces .vtp file,
// and the .pvd time series that ParaView opens, every file written atomically. Times in the
// .pvd files count from the time origin (a flume's release: negative while settling).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "engine/simulation.hpp"
#include "io/vtk.hpp"

namespace talus {

class FrameWriter {
 public:
  /// `forces`: also each frame's contact forces as force-chain lines (forces_*.vtp).
  FrameWriter(std::filesystem::path out, bool enabled, bool forces)
      : out_(std::move(out)), enabled_(enabled), forces_(forces) {}
  /// A frame of the current state, unless one was written at this step already.
  void write(const Simulation& sim);
  /// From now on the .pvd times count from t_s.
  void set_time_origin(double t_s) { origin_s_ = t_s; }
  /// The series so far, for a checkpoint (run/checkpoint.hpp).
  template <class Ar>
  void transfer(Ar& ar) {
    ar(origin_s_), ar(last_step_), ar(particles_), ar(walls_), ar(clumps_), ar(forces_series_);
  }

 private:
  void series(const char* name, const std::vector<PvdEntry>& entries) const;

  std::filesystem::path out_;
  bool enabled_, forces_;
  double origin_s_ = 0.0;
  std::uint64_t last_step_ = ~std::uint64_t{0};
  std::vector<PvdEntry> particles_, walls_, clumps_, forces_series_;
};

}  // namespace talus
