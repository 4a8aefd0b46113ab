// The OpenMP threads' wait (core/team_wait.cpp): spin some 10 µs, then sleep. What libgomp does
// with it is what this checks: between two parallel regions, a worker that spun libgomp's
// default (about 3 ms) would burn the whole of a 2 ms serial gap; one that sleeps burns little.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdlib>
#include <ctime>
#include <string>

#include "core/team_wait.hpp"

namespace {
double cpu_s(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

TEST(TeamWait, SpinCountSetBeforeTheRuntimeStarts) {
  if (std::getenv("OMP_WAIT_POLICY")) GTEST_SKIP() << "OMP_WAIT_POLICY set by the user: kept";
  const char* s = std::getenv("GOMP_SPINCOUNT");
  ASSERT_NE(s, nullptr);
  if (std::string(s) != talus::kTeamSpinCount) GTEST_SKIP() << "GOMP_SPINCOUNT set by the user: kept";
}

TEST(TeamWait, WorkersSleepThroughASerialGap) {
  if (std::getenv("OMP_WAIT_POLICY") || std::string(std::getenv("GOMP_SPINCOUNT")) != talus::kTeamSpinCount)
    GTEST_SKIP() << "the user's wait policy";
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  constexpr int kGaps = 100;
  constexpr double kGapS = 0.002;
  int sink = 0;
#pragma omp parallel reduction(+ : sink)
  sink += omp_get_thread_num();  // the team exists before the clock starts
  const double proc0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID), main0 = cpu_s(CLOCK_THREAD_CPUTIME_ID);
  for (int k = 0; k < kGaps; ++k) {
#pragma omp parallel reduction(+ : sink)
    sink += omp_get_thread_num();
    const timespec gap{0, static_cast<long>(kGapS * 1e9)};
    nanosleep(&gap, nullptr);
  }
  const double workers_s = (cpu_s(CLOCK_PROCESS_CPUTIME_ID) - proc0) - (cpu_s(CLOCK_THREAD_CPUTIME_ID) - main0);
  omp_set_num_threads(saved);
  EXPECT_EQ(sink % 1, 0);
  // Spinning through every gap: 0.2 s of the worker's CPU; sleeping after ~10 µs: a few ms.
  EXPECT_LT(workers_s, 0.25 * kGaps * kGapS) << "the worker spun through the gaps: libgomp did not take GOMP_SPINCOUNT";
}
