#pragma once
// Checkpoints of a run (docs/checkpoints.md): the complete state — the Simulation's
// (engine/state_io.cpp), the protocol's phase, the frame series, the camera and its files'
// lengths, run.log so far — in one file per checkpoint, checkpoint_<step>.tcp in the output
// folder, written atomically with a checksum (io/archive.hpp), the newest `keep` kept.
// `talus run --resume DIR` reads the newest that is intact, rebuilds the scenario it names,
// refuses one from another talus version or a scenario that changed, loads the state and goes
// on: the same bits as the run that was never interrupted, for any thread count.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/archive.hpp"

namespace talus {

/// What a checkpoint says about itself, read before anything is rebuilt.
struct CheckpointMeta {
  std::string talus_version;
  std::uint64_t scenario_hash = 0;  ///< checksum64 of the resolved scenario
  std::string scenario_path;        ///< absolute; empty: the built-in base case
  std::vector<std::string> overrides;
  std::uint64_t step = 0;
  double time_s = 0.0;
  double wall_s = 0.0;  ///< stepping time of the run up to this checkpoint
};
template <class Ar>
void transfer(Ar& ar, CheckpointMeta& m) {
  ar(m.talus_version), ar(m.scenario_hash), ar(m.scenario_path), ar(m.overrides), ar(m.step), ar(m.time_s), ar(m.wall_s);
}

/// checkpoint_<step, 12 digits>.tcp
std::string checkpoint_file_name(std::uint64_t step);
/// Whether a file name is one checkpoint_file_name makes.
bool is_checkpoint_file_name(const std::string& name);
/// The checkpoint files in `dir`, newest (highest step) first.
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& dir);
/// Removes all but the newest `keep`.
void prune_checkpoints(const std::filesystem::path& dir, int keep);

/// A checkpoint read back: its meta and the rest of the payload to load from.
struct LoadedCheckpoint {
  std::filesystem::path file;
  std::string payload;
  CheckpointMeta meta;
  std::vector<std::string> skipped;  ///< newer files that could not be used, and why
};
/// The newest intact checkpoint in `dir`; none (with `skipped` saying why each was refused) if
/// there is none. Damaged newer files are skipped, not deleted.
std::optional<LoadedCheckpoint> newest_checkpoint(const std::filesystem::path& dir, std::vector<std::string>& skipped);

/// When checkpoints are due: every `every_steps` steps (simulated time) and/or every
/// `every_wall_s` of wall time.
class CheckpointSchedule {
 public:
  CheckpointSchedule(std::uint64_t every_steps, double every_wall_s) : every_steps_(every_steps), every_wall_s_(every_wall_s) {}
  /// The next step at or after `step` + 1 at which one is due by simulated time (~0 if none).
  std::uint64_t next_step(std::uint64_t step) const {
    return every_steps_ ? step + every_steps_ - step % every_steps_ : ~std::uint64_t{0};
  }
  bool wall_due(double wall_now_s) const { return every_wall_s_ > 0 && wall_now_s - last_wall_s_ >= every_wall_s_; }
  bool due(std::uint64_t step, double wall_now_s) const {
    return (every_steps_ && step % every_steps_ == 0) || wall_due(wall_now_s);
  }
  void written(double wall_now_s) { last_wall_s_ = wall_now_s; }

 private:
  std::uint64_t every_steps_;
  double every_wall_s_, last_wall_s_ = 0.0;
};

}  // namespace talus
