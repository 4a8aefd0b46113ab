#pragma once
// A study over many machines (`mpirun -np N talus study STUDY.toml`, docs/studies.md): rank 0
// keeps the queue of runs and gathers what every run wrote; each rank runs the runs it is
// given as `talus run` processes on its own machine, as a local study does. MPI is initialised
// only when mpirun or srun started talus with more than one rank: a local study, `talus run`
// and a talus built without MPI never touch it. The messages are few and small (a request, a
// run's index, a finished run's small files), so every wait sleeps instead of spinning: the
// cores stay with the runs.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace talus {

/// What a rank sends rank 0 when one of its runs ends: enough for results.csv and the figures
/// on rank 0's disk, whether or not the ranks share a file system.
struct RunReport {
  std::uint64_t run = 0;  ///< index into the plan's runs
  std::int32_t exit_code = 0;
  double wall_s = 0.0;
  std::vector<std::string> files;     ///< relative to DIR/runs: NAME.log, NAME.exit, NAME/summary.json, ...
  std::vector<std::string> contents;  ///< each file's bytes
};
template <class Ar>
void transfer(Ar& ar, RunReport& r) {
  ar(r.run), ar(r.exit_code), ar(r.wall_s), ar(r.files), ar(r.contents);
}

class StudyRanks {
 public:
  /// Whether mpirun or srun started this process as one of several ranks (from the variables
  /// they set: OMPI_COMM_WORLD_SIZE, PMI_SIZE, or PMIX_RANK with SLURM_NTASKS).
  static bool launched_by_mpi();
  /// Whether this talus was built with MPI (CMake found it).
  static bool available();

  StudyRanks();  ///< MPI_Init; throws when built without MPI
  ~StudyRanks();  ///< waits for every rank (sleeping), then MPI_Finalize
  StudyRanks(const StudyRanks&) = delete;
  StudyRanks& operator=(const StudyRanks&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  int local_ranks() const { return local_size_; }  ///< ranks on this machine
  int local_rank() const { return local_rank_; }
  std::string host() const;

  /// Every rank's `ok`, and-ed (a plan each could read, a folder each could make).
  bool all(bool ok);
  /// Rank 0's value on every rank.
  std::uint64_t broadcast(std::uint64_t v);

  // A rank other than 0.
  /// The next run to do, from rank 0; none when the queue is empty (or the study stops).
  std::optional<std::uint64_t> request_run();
  void send_report(const RunReport& r);
  /// This rank has no run left and none running.
  void send_finished();

  // Rank 0.
  struct Incoming {
    enum Kind { kNothing, kRequest, kReport, kFinished } kind = kNothing;
    int from = -1;
    RunReport report;
  };
  /// One message if one has arrived (never waits).
  Incoming poll();
  void assign(int to, std::optional<std::uint64_t> run);

 private:
  int rank_ = 0, size_ = 1, local_size_ = 1, local_rank_ = 0;
};

}  // namespace talus
