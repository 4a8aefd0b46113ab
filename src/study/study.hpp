#pragma once
// `talus study` (docs/studies.md): a study file names a base scenario, one-at-a-time sweeps
// (key → values), a full factorial matrix, or both, the seeds per point and what was measured;
// every run is a `talus run` process of its own in DIR/runs/NAME, several side by side over
// the cores, and over many machines under mpirun (study/ranks.hpp). Started again, a study
// skips the runs that completed, resumes the ones a checkpoint holds and redoes the rest; a
// failed run is recorded with its end reason and exit code and does not stop the others.
// Results: study/results.hpp.
#include <string>

#include "study/plan.hpp"

namespace talus {

struct StudyOptions {
  std::string study_path;
  std::string out_dir;      ///< default: out/<study file's stem>
  bool dry_run = false;
  int processes = 0;        ///< runs side by side (per rank); 0: cores / threads_per_run
  int threads_per_run = 0;  ///< 0: the study file's, else 1
  bool quiet = false;
};

/// The process exit code: 0 when every run completed, kExitRuntimeError when some failed,
/// kExitInputError for a bad study file, kExitInterrupted after Ctrl-C / SIGTERM (the running
/// runs stop with a checkpoint; started again, the study goes on from them).
int run_study(const StudyOptions& opt, const char* talus_exe);

}  // namespace talus
