// What this CPU can do at best, the floors docs/performance.md sets each pass against: the
// clock (a chain of dependent integer adds, one cycle each), and the bandwidth of a pass that
// reads three arrays and writes one, as the body and contact passes stream their sphere
// arrays, at working sets from L2 to memory; one thread, then one per core.
//   ./build/bench/cpu_floors
#include <omp.h>

#include <algorithm>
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
}  // namespace

int main() {
  std::printf("clock_ghz,%.3f\n", clock_ghz());
  std::printf("working_set_mib,threads,gbps\n");
  for (double mib : {0.5, 4.0, 16.0, 64.0, 512.0})
    for (int t : {1, omp_get_num_procs()})
      std::printf("%.1f,%d,%.1f\n", mib, t, stream_gbps(static_cast<std::size_t>(mib * 1048576.0), t));
}
