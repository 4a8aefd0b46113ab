// The thread governor's rule (run/thread_governor.hpp) fed made-up loads on 2 cores: one busy
// process that comes and goes (a square wave), window by window as the governor measures it.
// The speeds that weigh the outcome are the ones measured on the 2-core VMs
// (bench/under_load.sh, bench/JOURNAL.md): 2 threads alone 1.3 of 1 thread, 2 threads beside
// the busy process 0.55, 1 thread beside it 1.0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "run/thread_governor.hpp"

namespace {
using talus::ThreadRule;

struct Outcome {
  int changes = 0;
  double work = 0.0, work_one_thread = 0.0;  // in one thread's seconds
  std::vector<int> counts;                   // per window
};

// The share of [a, b) in which a square wave of `period_s` (on for its first half, from
// `from_s` on) is on.
double on_share(double a, double b, double period_s, double from_s) {
  if (period_s <= 0.0) return b <= from_s ? 0.0 : (std::min(b, 1e300) - std::max(a, from_s)) / (b - a);
  double on = 0.0;
  const int steps = 600;
  for (int k = 0; k < steps; ++k) {
    const double t = a + (b - a) * (k + 0.5) / steps;
    if (t >= from_s && std::fmod(t - from_s, period_s) < 0.5 * period_s) on += 1.0;
  }
  return on / steps;
}

Outcome run(double period_s, double end_s, double from_s = 0.0, double until_s = 1e300) {
  ThreadRule rule(2);
  Outcome o;
  int threads = rule.threads();
  for (double t = 0.0; t + ThreadRule::kWindowS <= end_s + 1e-9; t += ThreadRule::kWindowS) {
    const double b = t + ThreadRule::kWindowS;
    const double load = b <= until_s ? on_share(t, b, period_s, from_s) : 0.0;  // busy cores
    // This window ran with `threads`: its work at the measured speeds.
    const double speed = threads == 1 ? 1.0 : (1.3 * (1.0 - load) + 0.55 * load);
    o.work += speed * ThreadRule::kWindowS;
    o.work_one_thread += 1.0 * ThreadRule::kWindowS;
    const int next = rule.decide(b, 2.0 - load);
    if (next != threads) ++o.changes;
    threads = next;
    o.counts.push_back(threads);
  }
  return o;
}
}  // namespace

TEST(ThreadRule, ALoadEveryTenthOfASecondChangesTheCountOnce) {
  const Outcome o = run(0.2, 120.0);  // on 0.1 s, off 0.1 s
  EXPECT_LE(o.changes, 1);
  EXPECT_GE(o.work, 0.99 * o.work_one_thread);
}

TEST(ThreadRule, NoLoadOfAnyPeriodMakesItFlapOrLose) {
  for (double period : {0.2, 0.4, 0.6, 1.0, 1.5, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0, 40.0, 60.0}) {
    const Outcome o = run(period, 300.0);
    // A few changes a minute at most once a load repeats (the hold at its cap, a rise and a
    // fall every kMaxHoldS and a little).
    EXPECT_LE(o.changes / 300.0, 0.15) << "period " << period << " s: " << o.changes << " changes";
    EXPECT_GE(o.work, 0.95 * o.work_one_thread) << "period " << period << " s";
  }
}

TEST(ThreadRule, FallsAtOnceRisesAfterTheHold) {
  // Free cores, then a load that stays from 10 s to 40 s, then free again.
  const Outcome o = run(0.0, 80.0, 10.0, 40.0);
  const auto at = [&](double t) { return o.counts[static_cast<std::size_t>(t / ThreadRule::kWindowS) - 1]; };
  EXPECT_EQ(at(9.9), 2);
  EXPECT_EQ(at(10.0 + 2 * ThreadRule::kWindowS), 1);  // within the first whole window of the load
  EXPECT_EQ(at(39.9), 1);
  EXPECT_EQ(at(40.0 + ThreadRule::kWindowsBeforeMore * ThreadRule::kWindowS + ThreadRule::kMinHoldS + 0.3), 2);
  EXPECT_EQ(o.changes, 2);
}

TEST(ThreadRule, AHoldThatGrewShrinksWhenTheLoadStops) {
  ThreadRule rule(2);
  double t = 0.0;
  // A rise undone within kFlapS, five times: the hold doubles to its cap.
  for (int k = 0; k < 5; ++k) {
    for (int w = 0; w < 3; ++w) rule.decide(t += ThreadRule::kWindowS, 1.0);  // loaded
    while (rule.threads() == 1) rule.decide(t += ThreadRule::kWindowS, 2.0);  // free until it rises
    rule.decide(t += ThreadRule::kWindowS, 1.0);
  }
  EXPECT_EQ(rule.hold_s(), ThreadRule::kMaxHoldS);
  for (int w = 0; w < 400; ++w) rule.decide(t += ThreadRule::kWindowS, 2.0);  // 120 s free
  EXPECT_LT(rule.hold_s(), ThreadRule::kMaxHoldS);
  EXPECT_EQ(rule.threads(), 2);
}
