#pragma once
// How a pass splits its items between the threads of a team: contiguous blocks of equal work,
// sized by each thread's measured speed, and the team's barrier. Blocks never change results:
// every item's sums have a fixed order whichever thread does them (ARCHITECTURE.md,
// "Determinism").
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace talus {

/// This thread's contiguous block [begin, end) of 0..n-1 such that every thread of the team
/// gets a share of work_before(n) in proportion to its speed (equal shares without speeds);
/// work_before(k) is the (monotone) work of items 0..k-1. Every thread computes every boundary
/// from the same speeds, so the blocks tile 0..n-1.
template <class Work>
std::pair<std::size_t, std::size_t> balanced_block(std::size_t n, const Work& work_before,
                                                   const std::vector<double>* speed = nullptr) {
  const auto nt = static_cast<std::uint64_t>(omp_get_num_threads());
  const auto t = static_cast<std::uint64_t>(omp_get_thread_num());
  const std::uint64_t total = work_before(n);
  const bool weighted = speed && speed->size() >= nt && nt > 1;
  double all = 0.0;
  if (weighted)
    for (std::uint64_t u = 0; u < nt; ++u) all += (*speed)[u];
  auto start = [&](std::uint64_t part) {
    std::uint64_t target = total * part / nt;
    if (weighted) {
      double before = 0.0;
      for (std::uint64_t u = 0; u < part; ++u) before += (*speed)[u];
      target = static_cast<std::uint64_t>(static_cast<double>(total) * (before / all));
    }
    std::size_t lo = 0, hi = n;  // first k with work_before(k) >= target
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (work_before(mid) < target) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  };
  return {t == 0 ? 0 : start(t), t + 1 == nt ? n : start(t + 1)};
}

/// The team's barrier. libgomp's makes a system call (a futex wake) every time, 1.3 µs even in
/// a team of one, so callers skip it there (bench/ab.sh on talus_bench: 0.92-0.98 of the time).
inline void team_barrier() {
#pragma omp barrier
}

/// Per thread of a pass: the smoothed seconds per unit of work (`cost`, measured inside the
/// pass) and the speeds its blocks are sized with (`speed`, set before the pass). The two
/// vCPUs of the VMs we run on are at times 1.4x apart, and a static split makes every step
/// wait for the slower one (talus_bench's per-thread pass times, 2 threads).
struct ThreadSpeeds {
  std::vector<double> cost, speed;

  /// Before a pass: one entry per thread, the speeds from the costs (relative to the fastest,
  /// at least a third), the same for every thread; equal shares until measured.
  void update(std::size_t threads) {
    cost.resize(threads, 0.0);
    double lo = 1e300;
    for (double c : cost) lo = std::min(lo, c);
    speed.assign(cost.size(), 1.0);
    if (!(lo > 0.0)) return;
    for (std::size_t u = 0; u < cost.size(); ++u) speed[u] = std::clamp(lo / cost[u], 1.0 / 3.0, 1.0);
  }
  /// Inside a pass, by each thread: its time for `work` units, smoothed over steps.
  void record(double seconds, std::uint64_t work) {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    if (t >= cost.size() || work == 0 || omp_get_num_threads() < 2) return;
    const double sample = seconds / static_cast<double>(work);
    cost[t] = cost[t] > 0.0 ? 0.9 * cost[t] + 0.1 * sample : sample;
  }
  /// After a run of many steps in one team: thread u's cost from the run, half the last value
  /// and half this run's.
  void smooth_run(std::size_t u, double sample) { cost[u] = cost[u] > 0.0 ? 0.5 * cost[u] + 0.5 * sample : sample; }
};

}  // namespace talus
