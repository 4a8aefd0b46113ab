#pragma once
// A study's runs, kept going: `processes` `talus run` children at a time on each rank (each
// dies with the study: PR_SET_PDEATHSIG), the next taken from the queue (rank 0's, or asked of
// it), a run whose folder another process holds waited for, each run's end recorded as it comes
// and results.csv rewritten after every run (rank 0). SIGINT or SIGTERM: the runs checkpoint
// and stop, and the study started again resumes them. Private to study/: study.cpp runs it
// after planning and the checks on the output folder.
#include <filesystem>

#include "study/plan.hpp"
#include "study/ranks.hpp"
#include "study/study.hpp"

namespace talus {

/// The process exit code of the study: 0 when every run completed.
int run_scheduled(const StudyPlan& plan, const StudyOptions& opt, const std::filesystem::path& out,
                  const char* talus_exe, StudyRanks* ranks, int processes);

}  // namespace talus
