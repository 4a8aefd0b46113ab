#pragma once
// What a run leaves behind besides its frames: run.log (Log), lost.csv and its summary by
// exit face, the deposit analysis and its CSVs, clumps.csv, and summary.json, all written
// atomically, also after a physics fault or an interrupt.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "analysis/deposit.hpp"
#include "run/camera.hpp"
#include "run/protocol.hpp"
#include "scenario/build.hpp"

namespace talus {

/// run.log's lines, echoed to stderr unless quiet.
class Log {
 public:
  explicit Log(bool echo) : echo_(echo) {}
  void line(const std::string& s) {
    text_ += s + "\n";
    if (echo_) std::fprintf(stderr, "%s\n", s.c_str());
  }
  const std::string& text() const { return text_; }
  /// A resumed run's log: the earlier part, as its checkpoint kept it.
  void restore(std::string text) { text_ = std::move(text); }

 private:
  bool echo_;
  std::string text_;
};

/// The run's header in the log: what was built (counts, flume, clump shapes, the time step).
void log_run_header(Log& log, const Scenario& sc, const BuiltRun& built);

/// lost.csv (when anything left the domain) and a line per exit face in the log.
void report_losses(const Simulation& sim, const RunProtocol& protocol, const std::filesystem::path& out, Log& log);

/// What the deposit analysis measures in this run: none without a [flume] or a flow line.
std::optional<DepositConfig> deposit_config_of(const Scenario& sc, const Simulation& sim);
/// The deposit of the state now (no files).
DepositResult deposit_now(const Simulation& sim, const DepositConfig& dc);

/// With a [flume] or a flow line: runout and deposition (docs/analysis.md) and their CSVs.
std::optional<DepositResult> analyse_deposit_of(const Scenario& sc, const Simulation& sim,
                                                const std::filesystem::path& out);

struct RunEnd {
  std::string scenario;
  EndReason end_reason = EndReason::kEndTime;
  double wall_s = 0.0, initial_mass_kg = 0.0;
  int threads = 1;
  int threads_min = 1;                ///< the fewest the governor ran on (the load)
  std::uint64_t thread_changes = 0;
  std::uint64_t checkpoints = 0;      ///< written by this process
  double checkpoint_write_s = 0.0;    ///< their wall time, all together
  double checkpoint_bytes = 0.0;      ///< the last one's size
  std::string resumed_from;           ///< the checkpoint this process started from, if any
  int ranks = 1;                      ///< MPI ranks of the run (engine/decomposition.hpp)
  double rank_imbalance_max = 1.0;    ///< the largest rank's work over the mean, at the worst split
};
/// summary.json, and the final lines of the log (the runout last: the answer a user waits for).
void write_summary(const RunEnd& end, const Scenario& sc, const BuiltRun& built, const RunProtocol& protocol,
                   const std::optional<DepositResult>& deposit, const Camera& camera,
                   const std::filesystem::path& out, Log& log);

}  // namespace talus
