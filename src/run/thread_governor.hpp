#pragma once
// The run's thread count under load (docs/performance.md, "Under load"). OpenMP threads that
// wait at a barrier for a partner the OS has descheduled (another process took its core) make
// the whole team wait a time slice: beside one busy process on a 2-core machine, 2 threads ran
// at a quarter of their speed alone, below 1 thread's. So between slices of steps the governor
// measures, every 0.3 s, how much of the cores other processes use (the cores' busy time
// from /proc/stat less this process's CPU time) and runs on the cores left: fewer threads when
// others take cores, more again when they leave, never more than asked for. Results do not
// change: they are the same bits for any thread count (ARCHITECTURE.md, "Determinism").
#include <cstdint>
#include <string>
#include <vector>

namespace talus {

class ThreadGovernor {
 public:
  /// `max_threads`: what the run may use; `adapt` false keeps it fixed.
  ThreadGovernor(int max_threads, bool adapt);
  /// After a slice of steps: the thread count for the next ones (set with omp_set_num_threads).
  /// `sim_time_s` only for the log lines.
  int after_slice(double sim_time_s);
  int threads() const { return threads_; }
  int max_threads() const { return max_; }
  int min_threads_used() const { return min_used_; }
  std::uint64_t changes() const { return changes_; }
  /// Lines for run.log since the last call (changes, and why).
  std::vector<std::string> take_log_lines();

 private:
  struct CpuTimes {
    double busy = 0.0, total = 0.0;  // jiffies of the cores this process may run on
    bool ok = false;
  };
  CpuTimes read_cpu_times() const;
  static double process_cpu_s();
  static double wall_s();

  int max_, threads_, min_used_;
  bool adapt_, cycle_ = false;  // cycle: a test's switch (TALUS_TEST_THREAD_CYCLE), every slice another count
  std::vector<int> cpus_;      // the cores this process may run on
  double window_start_wall_ = 0.0, window_start_cpu_ = 0.0;
  CpuTimes window_start_times_;
  int pending_up_ = 0;  // windows in a row that said more cores are free
  std::uint64_t changes_ = 0;
  std::vector<std::string> lines_;
};

}  // namespace talus
