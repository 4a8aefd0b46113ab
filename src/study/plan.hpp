#pragma once
// A study file read and turned into its runs (docs/studies.md): the base scenario, the
// matrix's combinations and each sweep's values (points), the seeds per point, the measured
// results a point is compared with. Every run's scenario is loaded before any starts; runs
// whose resolved scenarios are identical (a sweep's value that is the base's) are run once.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "scenario/scenario.hpp"

namespace talus {

/// What was measured for some of a study's points ([[measured]]): a runout, a maximum runout,
/// a deposition profile along the flow (x from the toe, height), any of them.
struct MeasuredCase {
  std::string label;
  std::vector<std::pair<std::string, std::string>> where;  ///< the points it is for: key = value (none: every point)
  double runout_m = std::numeric_limits<double>::quiet_NaN();
  double max_runout_m = std::numeric_limits<double>::quiet_NaN();
  std::string profile_file;
  std::vector<double> profile_x_m, profile_height_m;
  bool profile_max = true;  ///< compare with the run's highest height across the flume (a side photograph), else its
                            ///< mean; measured[].profile_height, whose declared default this is (tests/study)
};

/// One run of a study: its folder name and the --set overrides over the base.
struct StudyRun {
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::string name;       ///< its folder in DIR/runs (an identical earlier run's, when same_as is set)
  std::size_t point = 0;  ///< index of its parameter point (summary.csv's row)
  int seed_index = 0;
  std::vector<std::pair<std::string, std::string>> values;  ///< the varied keys and their values (seed included)
  std::vector<std::string> overrides;                        ///< everything passed as --set
  std::size_t same_as = kNone;  ///< an earlier run with the same resolved scenario: not run again, its results shared
  std::uint64_t scenario_hash = 0;
};

/// A point's group: the matrix, or one [[sweep]] (figures and rankings are per group).
struct StudyGroup {
  std::string name;  ///< "matrix", or the sweep's keys joined by " + "
  std::vector<std::string> keys;
  std::vector<std::size_t> points;
};

struct StudyPlan {
  std::string study_path;
  std::string title;
  std::string base;  ///< the base scenario's path; empty: the built-in base case
  std::vector<std::string> varied_keys;
  std::vector<StudyRun> runs;
  std::vector<StudyGroup> groups;
  std::vector<std::size_t> point_group;     ///< per point
  std::vector<std::size_t> point_measured;  ///< per point: index into measured, or StudyRun::kNone
  std::vector<MeasuredCase> measured;
  int threads_per_run = 1, processes = 0;
  std::size_t points() const { return point_group.size(); }
  /// The runs to start: each distinct scenario once.
  std::size_t distinct_runs() const;
};

/// Every key a study file may hold (io/toml_schema.hpp), and its Markdown table (docs/study_keys.md).
struct Schema;
const Schema& study_schema();
std::string study_schema_markdown();

/// Reads and checks a study file (InputError naming the file, line and key), lists its runs and
/// loads each one's scenario.
StudyPlan plan_study(const std::string& path);

/// Run r's scenario, loaded (not built) as its `talus run` process loads it; InputError if refused.
Scenario load_run_scenario(const StudyPlan& plan, const StudyRun& r);

/// A fingerprint of the plan (names and overrides): every rank of an MPI study must have made
/// the same one.
std::uint64_t plan_fingerprint(const StudyPlan& plan);

}  // namespace talus
