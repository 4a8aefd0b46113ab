#pragma once
// What a study's run folders hold, gathered: each run's state (to do, to resume, done,
// failed), results.csv (a row per run), summary.csv (a row per point: mean, spread, min, max
// over seeds; with [[measured]] the error measures and each point's rank in its group).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "study/plan.hpp"

namespace talus {

/// A file of a run folder (talus' own, under the study's folder) through the one input
/// reader: its text, or empty when it is missing, not a regular file or over 64 MiB.
std::string read_run_text(const std::filesystem::path& file);

/// summary.json's top-level values as text (numbers as written, strings without quotes).
std::map<std::string, std::string> read_summary(const std::filesystem::path& file);

/// Whether an end reason is a run that completed (at rest, at its end time or its time limit).
bool is_complete_end(const std::string& end_reason);

enum class RunState { kTodo, kResume, kDone, kFailed };
/// From a run folder: done or failed by its summary, to resume when it has a checkpoint.
RunState run_state(const std::filesystem::path& dir);

/// Why the run folder `dir` is not this study's run of the scenario whose checksum as loaded
/// is `loaded_hash` (Scenario::loaded_hash): its summary or its checkpoint is of another
/// scenario (the base, a file it reads or the study's values changed since), or its checkpoint
/// is of another talus version. A checkpoint carries the checksum after the build, which
/// `built_hash` gives (it builds the run's scenario: called only for a run with a checkpoint;
/// empty: the summary alone is checked).
/// None when it is this study's, or holds neither yet (a summary written before summaries
/// carried the checksum is taken as it is).
std::optional<std::string> foreign_run(const std::filesystem::path& dir, std::uint64_t loaded_hash,
                                       const std::function<std::uint64_t()>& built_hash);

/// A run folder to resume whose checkpoints are all damaged cannot resume: they are renamed
/// (checkpoint_*.tcp.damaged, kept for a look) so that the run starts afresh instead of failing
/// at every start of the study. Returns the files renamed.
std::vector<std::filesystem::path> set_aside_damaged_checkpoints(const std::filesystem::path& dir);

/// Writes DIR/results.csv and DIR/summary.csv (atomically) from the run folders as they are.
/// Returns, with [[measured]], per group its points from best to worst agreement (the lines
/// printed at the study's end); empty without.
std::string write_study_results(const StudyPlan& plan, const std::filesystem::path& out);

/// DIR/study.json: the plan as `talus plot DIR` reads it (groups and their points, each point's
/// values, the measurements with their profiles, the runs' folders).
void write_study_json(const StudyPlan& plan, const std::filesystem::path& out);

}  // namespace talus
