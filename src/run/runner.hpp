#pragma once
// `talus run`: load, validate, build, then step with snapshots, progress and a log, and write
// the summary. Nothing is created in the output folder until the input has been accepted.
#include <cstdint>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace talus {

struct Scenario;  // scenario/scenario.hpp
class Simulation;  // engine/simulation.hpp

struct RunOptions {
  std::string scenario_path;  ///< empty: the built-in base case (the paper's 45°, 800 mm, 80 kg)
  std::string out_dir;
  std::vector<std::string> overrides;
  int threads = 0;  ///< 0 = OpenMP's default
  bool quiet = false;
  /// Keep the thread count whatever the load (else run/thread_governor.hpp adapts it).
  bool fixed_threads = false;
  /// Run even when the output may not fit the free space.
  bool skip_resource_check = false;
  /// Continue the run in this folder from its newest intact checkpoint (the scenario and
  /// overrides are the checkpoint's; out_dir is this folder).
  std::string resume_dir;
};

/// Set by `talus study` in each run's environment to its own pid: the run then gets SIGTERM
/// (checkpoint and stop) when the study ends, however it ends, and stops at once if the
/// study is gone before the run starts.
inline constexpr const char* kParentPidEnv = "TALUS_STUDY_PID";

/// Returns the process exit code (0, kExitInputError, kExitPhysicsFault). SIGINT/SIGTERM end
/// the run after the current frame with end_reason = "interrupted" and a complete folder.
int run_scenario(const RunOptions& opt);

/// The wall time a run may take at most (a flume's settling and flow at their limits), from
/// the reference machine's lowest throughput per thread: an estimate that errs long.
double estimate_wall_s(const Scenario& sc, const Simulation& sim, int threads);

/// A checksum of the resolved scenario (every key after extends and --set): a checkpoint
/// resumes only the scenario it was written for; a study runs identical scenarios once.
std::uint64_t scenario_hash(const Scenario& sc);
/// The same of a resolved table: a built run's (BuiltRun::resolved), which checkpoints carry.
std::uint64_t scenario_hash(const toml::table& resolved);

/// `talus check`: validates and builds the scenario and prints what the run would be (counts,
/// memory, time-step safety, estimated wall time) without running or writing anything.
int check_scenario(const RunOptions& opt);

}  // namespace talus
