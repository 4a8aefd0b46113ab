// What this CPU can do at best, the floors docs/performance.md sets each pass against: the
// clock (a chain of dependent integer adds, one cycle each), and the bandwidth of a pass that
// reads three arrays and writes one, as the body and contact passes stream their sphere
// arrays, at working sets from L2 to memory; one thread, then one per core. Then what two
// threads get of the two cores: the arithmetic rate of each (independent multiply-adds as
// separate multiplies and adds) alone and with the other running, and the time a cache line
// takes to cross between them (two threads taking turns on one atomic): on these VMs both
// change with how the host places the two vCPUs (docs/performance.md, "Two threads").
//   ./build/bench/cpu_floors
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace {
double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double clock_ghz() {
  double best = 0.0;
  for (int round = 0; round < 5; ++round) {
    std::uint64_t a = round, n = 400'000'000;
    const double t0 = now_s();
    for (std::uint64_t k = 0; k < n; ++k) asm volatile("add $1, %0" : "+r"(a));  // 1 cycle, dependent
    const double t = now_s() - t0;
    best = std::max(best, static_cast<double>(n) / t * 1e-9);
  }
  return best;
}

// GB/s of x[k] = a[k] + b[k] * c[k] over arrays of `bytes` in all (4 arrays), best of rounds.
double stream_gbps(std::size_t bytes, int threads) {
  const std::size_t n = bytes / (4 * sizeof(double));
  std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 0.5), x(n, 0.0);
  const std::size_t reps = std::max<std::size_t>(1, (std::size_t{4} << 30) / bytes);
  double best = 0.0;
  for (int round = 0; round < 3; ++round) {
    const double t0 = now_s();
    for (std::size_t r = 0; r < reps; ++r) {
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::size_t k = 0; k < n; ++k) x[k] = a[k] + b[k] * c[k];
      asm volatile("" ::"r"(x.data()) : "memory");
    }
    const double t = now_s() - t0;
    best = std::max(best, static_cast<double>(reps * 4 * n * sizeof(double)) / t * 1e-9);
  }
  return best;
}
// GFLOP/s of one thread's arithmetic (32 independent chains of a * x + b, no memory: enough
// chains that the FP units, not the chains' latency, set the rate).
double flops_gps(double seconds) {
  double x[32];
  for (int k = 0; k < 32; ++k) x[k] = 1.0 + k;
  const double a = 0.999999, b = 1e-7;
  std::uint64_t n = 0;
  const double t0 = now_s();
  double t = t0;
  while (t - t0 < seconds) {
    for (int r = 0; r < 1000000; ++r)
      for (double& v : x) v = v * a + b;
    n += 1000000 * 4;
    asm volatile("" ::"r"(x) : "memory");
    t = now_s();
  }
  return static_cast<double>(n) * 16.0 / (t - t0) * 1e-9;
}

// One way of a cache line between two threads, ns: they take turns on one atomic.
double line_crossing_ns() {
  std::atomic<std::uint64_t> turn{0};
  constexpr std::uint64_t kRounds = 200000;
  double t0 = 0, t1 = 0;
#pragma omp parallel num_threads(2)
  {
    const std::uint64_t me = static_cast<std::uint64_t>(omp_get_thread_num());
#pragma omp barrier
    if (me == 0) t0 = now_s();
    for (std::uint64_t k = me; k < 2 * kRounds; k += 2) {
      while (turn.load(std::memory_order_acquire) != k) {
      }
      turn.store(k + 1, std::memory_order_release);
    }
    if (me == 0) t1 = now_s();
  }
  return (t1 - t0) / (2.0 * kRounds) * 1e9;
}
}  // namespace

int main() {
  std::printf("clock_ghz,%.3f\n", clock_ghz());
  std::printf("working_set_mib,threads,gbps\n");
  for (double mib : {0.5, 4.0, 16.0, 64.0, 512.0})
    for (int t : {1, omp_get_num_procs()})
      std::printf("%.1f,%d,%.1f\n", mib, t, stream_gbps(static_cast<std::size_t>(mib * 1048576.0), t));
  if (omp_get_num_procs() < 2) return 0;
  const double alone = flops_gps(1.0);
  double both[2] = {0, 0};
#pragma omp parallel num_threads(2)
  both[omp_get_thread_num()] = flops_gps(1.0);
  std::printf("gflops_one_thread_alone,%.2f\ngflops_each_of_two,%.2f,%.2f\n", alone, both[0], both[1]);
  std::printf("line_crossing_ns,%.0f\n", line_crossing_ns());
}
