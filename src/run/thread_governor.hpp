#pragma once
// The run's thread count under load (docs/performance.md, "Under load"). OpenMP threads that
// wait at a barrier for a partner the OS has descheduled (another process took its core) make
// the whole team wait: beside one busy process on a 2-core machine, 2 threads ran at 0.6-0.7
// of 1 thread's speed (0.28 before their waits yielded the core, core/team_wait.hpp;
// bench/under_load.sh). So
// between slices of steps the governor measures, every 0.3 s, how much of the cores other
// processes use (the cores' busy time from /proc/stat less this process's CPU time) and runs on
// the cores left: fewer threads when others take cores, more again when they leave, never more
// than asked for. Results do not change: they are the same bits for any thread count
// (ARCHITECTURE.md, "Determinism"). The rule (ThreadRule) does not flap: a load that comes and
// goes holds the count for longer and longer.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace talus {

/// The governor's decision from one window's measurement, apart from the measuring (so that a
/// test can feed it any load). Fewer threads at once when the free cores fall below the count
/// (oversubscribed teams collapse); more only after kWindowsBeforeMore windows in a row that
/// say so, and no sooner than `hold_s` after the last fall. A rise undone by a fall within
/// kFlapS doubles the hold (1 s up to kMaxHoldS); kQuietS without a change halves it again.
/// A load that comes and goes every 0.1 s averages out over a window (one count, no change);
/// one that comes and goes every few seconds meets a hold that grows: a change every 8 s at
/// most, once it repeats.
class ThreadRule {
 public:
  static constexpr double kWindowS = 0.3;   // some 30 jiffies per core, a few OS time slices
  static constexpr double kRoundUp = 0.45;  // 1.55 free cores → 2 threads: waits that yield cost little
  static constexpr int kWindowsBeforeMore = 3;
  static constexpr double kMinHoldS = 1.0, kMaxHoldS = 16.0, kFlapS = 10.0, kQuietS = 30.0;

  explicit ThreadRule(int max_threads) : max_(std::max(1, max_threads)), threads_(max_) {}
  /// The count for the next window, given the cores other processes left free in this one
  /// (ending at now_s).
  int decide(double now_s, double free_cores);
  int threads() const { return threads_; }
  double hold_s() const { return hold_s_; }

 private:
  int max_, threads_;
  int pending_up_ = 0;                   // windows in a row that said more cores are free
  double hold_s_ = kMinHoldS;
  double last_fall_s_ = -1e300, last_rise_s_ = -1e300, last_change_s_ = -1e300, last_halving_s_ = -1e300;
};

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
  ThreadRule rule_;
  bool adapt_, cycle_ = false;  // cycle: a test's switch (TALUS_TEST_THREAD_CYCLE), every slice another count
  std::vector<int> cpus_;      // the cores this process may run on
  double window_start_wall_ = 0.0, window_start_cpu_ = 0.0;
  CpuTimes window_start_times_;
  std::uint64_t changes_ = 0;
  std::vector<std::string> lines_;
};

}  // namespace talus
