#include "run/thread_governor.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>

namespace talus {
namespace {
constexpr std::size_t kMaxLogLines = 20;
}  // namespace

int ThreadRule::decide(double now_s, double free_cores) {
  const int fit = std::clamp(static_cast<int>(std::floor(free_cores + kRoundUp)), 1, max_);
  if (now_s - std::max(last_change_s_, last_halving_s_) >= kQuietS && hold_s_ > kMinHoldS) {
    hold_s_ = std::max(kMinHoldS, 0.5 * hold_s_);
    last_halving_s_ = now_s;
  }
  int next = threads_;
  if (fit < threads_) {
    next = fit;
    pending_up_ = 0;
    if (now_s - last_rise_s_ < kFlapS) hold_s_ = std::min(kMaxHoldS, 2.0 * hold_s_);
    last_fall_s_ = now_s;
  } else if (fit > threads_) {
    if (++pending_up_ >= kWindowsBeforeMore && now_s - last_fall_s_ >= hold_s_) {
      next = fit;
      pending_up_ = 0;
      last_rise_s_ = now_s;
    }
  } else {
    pending_up_ = 0;
  }
  if (next != threads_) last_change_s_ = now_s;
  threads_ = next;
  return threads_;
}

ThreadGovernor::ThreadGovernor(int max_threads, bool adapt)
    : max_(std::max(1, max_threads)), threads_(max_), min_used_(max_), rule_(max_), adapt_(adapt && max_ > 1) {
  if (const char* c = std::getenv("TALUS_TEST_THREAD_CYCLE")) cycle_ = *c && *c != '0' && max_ > 1;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) cpus_.push_back(c);
  window_start_wall_ = wall_s();
  window_start_cpu_ = process_cpu_s();
  window_start_times_ = read_cpu_times();
  if (adapt_ && !window_start_times_.ok) {
    adapt_ = false;
    lines_.push_back("threads: /proc/stat cannot be read: the thread count stays fixed whatever the load");
  }
}

double ThreadGovernor::wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double ThreadGovernor::process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

ThreadGovernor::CpuTimes ThreadGovernor::read_cpu_times() const {
  CpuTimes t;
  std::ifstream in("/proc/stat");
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, 3, "cpu") != 0) break;
    if (line.size() < 4 || line[3] < '0' || line[3] > '9') continue;  // the all-cores line
    std::istringstream ls(line.substr(3));
    int cpu = -1;
    ls >> cpu;
    if (!std::binary_search(cpus_.begin(), cpus_.end(), cpu)) continue;
    // user nice system idle iowait irq softirq steal: idle and iowait are free time
    double v[8] = {};
    for (double& x : v) ls >> x;
    const double total = v[0] + v[1] + v[2] + v[3] + v[4] + v[5] + v[6] + v[7];
    t.total += total;
    t.busy += total - v[3] - v[4];
    t.ok = true;
  }
  return t;
}

int ThreadGovernor::after_slice(double sim_time_s) {
  if (cycle_) {
    threads_ = threads_ % max_ + 1;
    min_used_ = std::min(min_used_, threads_);
    ++changes_;
    return threads_;
  }
  if (!adapt_) return threads_;
  const double now = wall_s();
  if (now - window_start_wall_ < ThreadRule::kWindowS) return threads_;
  const double cpu = process_cpu_s();
  const CpuTimes times = read_cpu_times();
  const double wall = now - window_start_wall_;
  const double jiffies = times.total - window_start_times_.total;
  const double busy_fraction = jiffies > 0 ? (times.busy - window_start_times_.busy) / jiffies : 0.0;
  const double ours = (cpu - window_start_cpu_) / wall;  // cores this process kept busy
  window_start_wall_ = now, window_start_cpu_ = cpu, window_start_times_ = times;
  if (!(jiffies > 0)) return threads_;
  const double cores = static_cast<double>(cpus_.size());
  const double others = std::clamp(busy_fraction * cores - ours, 0.0, cores);
  const int next = rule_.decide(now, cores - others);
  if (next == threads_) return threads_;
  if (changes_ < kMaxLogLines)
    lines_.push_back(fmt::format("threads: {} from t = {:.4g} s: other processes keep {:.2f} of the {} cores busy "
                                 "(this run used {:.2f}){}",
                                 next, sim_time_s, others, cpus_.size(), ours,
                                 next < threads_ ? " — the machine is oversubscribed" : ""));
  else if (changes_ == kMaxLogLines)
    lines_.push_back("threads: further changes with the load are not logged (summary.json counts them)");
  ++changes_;
  threads_ = next;
  min_used_ = std::min(min_used_, threads_);
  return threads_;
}

std::vector<std::string> ThreadGovernor::take_log_lines() {
  std::vector<std::string> l;
  l.swap(lines_);
  return l;
}

}  // namespace talus
