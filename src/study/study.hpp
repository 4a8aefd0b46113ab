#pragma once
// `talus study` (docs/studies.md): a study file names a base scenario, one-at-a-time sweeps
// (key → values), a full factorial matrix, or both, and the seeds per point; every run is a
// `talus run` process of its own in DIR/runs/NAME, several side by side over the cores.
// Started again, a study skips the runs that completed, resumes the ones a checkpoint holds
// and redoes the rest; a failed run is recorded with its end reason and exit code and does
// not stop the others. results.csv has a row per run, summary.csv the mean, standard
// deviation, min and max over seeds per point.
#include <string>
#include <vector>

namespace talus {

struct StudyOptions {
  std::string study_path;
  std::string out_dir;      ///< default: out/<study file's stem>
  bool dry_run = false;
  int processes = 0;        ///< runs side by side; 0: cores / threads_per_run
  int threads_per_run = 0;  ///< 0: the study file's, else 1
  bool quiet = false;
};

/// One run of a study: its folder name and the --set overrides over the base.
struct StudyRun {
  std::string name;
  std::size_t point = 0;  ///< index of its parameter point (summary.csv's row)
  int seed_index = 0;
  std::vector<std::pair<std::string, std::string>> values;  ///< the varied keys and their values (seed included)
  std::vector<std::string> overrides;                        ///< everything passed as --set
};

struct StudyPlan {
  std::string base;  ///< the base scenario's path; empty: the built-in base case
  std::vector<std::string> varied_keys;
  std::vector<StudyRun> runs;
  int threads_per_run = 1, processes = 0;
};

/// Reads and checks a study file (InputError naming the file, line and key), and lists its runs.
StudyPlan plan_study(const std::string& path);

/// The process exit code: 0 when every run completed, kExitRuntimeError when some failed,
/// kExitInputError for a bad study file, kExitInterrupted after Ctrl-C / SIGTERM (the running
/// runs stop with a checkpoint; started again, the study goes on from them).
int run_study(const StudyOptions& opt, const char* talus_exe);

}  // namespace talus
