#include "server/tick_lateness.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace virep::server {
namespace {

constexpr std::int64_t kUs = 1000;

GTEST_TEST(TickLatenessTest, EmptyCountsHaveNoLateness) {
  const LatenessCounts c;
  EXPECT_EQ(c.Total(), 0u);
  EXPECT_EQ(c.QuantileMs(0.99), 0.0);
}

// The quantile is the upper edge of its bin: never below the true value, at most one bin above.
GTEST_TEST(TickLatenessTest, AQuantileIsTheUpperEdgeOfItsBinAndNeverBelowTheTrueValue) {
  std::mt19937 rng(7);
  std::exponential_distribution<double> exp_us(1.0 / 60.0);  // wake-up delays, mean 60 us
  LatenessHistogram h;
  std::vector<double> ms;
  for (int i = 0; i < 20000; ++i) {
    const auto ns = static_cast<std::int64_t>(exp_us(rng) * kUs);
    h.Add(ns);
    ms.push_back(static_cast<double>(ns) * 1e-6);
  }
  std::sort(ms.begin(), ms.end());
  const LatenessCounts c = h.Snapshot();
  ASSERT_EQ(c.Total(), 20000u);
  for (const double q : {0.5, 0.9, 0.99, 0.999}) {
    const double truth = ms[static_cast<size_t>(std::ceil(q * 20000)) - 1];
    const double got = c.QuantileMs(q);
    EXPECT_GE(got, truth) << q;
    EXPECT_LE(got, truth + 0.025 + 1e-12) << q;
    EXPECT_NEAR(got / 0.025, std::round(got / 0.025), 1e-9) << q;  // a bin edge
  }
}

// 99 ticks on time and one 3 ms late: the p99 is on time, the p99.9 and the max are not; one
// more late tick moves the p99 onto it.
GTEST_TEST(TickLatenessTest, TheP99CountsTheLateTicksRank) {
  LatenessHistogram h;
  for (int i = 0; i < 99; ++i) h.Add(10 * kUs);
  h.Add(3000 * kUs);
  EXPECT_DOUBLE_EQ(h.Snapshot().QuantileMs(0.99), 0.025);
  EXPECT_DOUBLE_EQ(h.Snapshot().QuantileMs(1.0), 3.025);
  h.Add(3000 * kUs);
  EXPECT_DOUBLE_EQ(h.Snapshot().QuantileMs(0.99), 3.025);
}

// Beyond the last bin edge (10 ms) the lateness is not known: the quantile says so (infinite);
// a negative lateness (a tick that ran at its due time, the clocks read apart) is on time.
GTEST_TEST(TickLatenessTest, LaterThanTheBinsIsInfiniteAndEarlyIsOnTime) {
  LatenessHistogram h;
  h.Add(-5 * kUs);
  EXPECT_DOUBLE_EQ(h.Snapshot().QuantileMs(1.0), 0.025);
  h.Add(50'000 * kUs);
  EXPECT_TRUE(std::isinf(h.Snapshot().QuantileMs(1.0)));
  EXPECT_EQ(h.Snapshot().n.back(), 1u);
}

// A window's counts: the later snapshot less the earlier; sessions add up.
GTEST_TEST(TickLatenessTest, WindowsSubtractAndSessionsAdd) {
  LatenessHistogram a, b;
  for (int i = 0; i < 10; ++i) a.Add(100 * kUs);
  const LatenessCounts before = a.Snapshot();
  for (int i = 0; i < 5; ++i) a.Add(2000 * kUs);
  const LatenessCounts window = a.Snapshot() - before;
  EXPECT_EQ(window.Total(), 5u);
  EXPECT_DOUBLE_EQ(window.QuantileMs(0.5), 2.025);
  b.Add(0);
  LatenessCounts all = a.Snapshot();
  all += b.Snapshot();
  EXPECT_EQ(all.Total(), 16u);
  EXPECT_DOUBLE_EQ(all.QuantileMs(1.0 / 16.0), 0.025);
}

// The rule of a waiting tick's due time, at the boundaries: a pose before the spacing waits for
// it, one within the window is due on arrival, one past the deadline (the thread woke late) is
// due at the deadline; no pose, or a loop that may not pull in, is due at the deadline.
GTEST_TEST(TickLatenessTest, AWaitingTickIsDueOnItsPosesArrivalWithinTheSpacingAndTheDeadline) {
  using TP = std::chrono::steady_clock::time_point;
  using std::chrono::microseconds;
  const TP previous{microseconds(10'000)};
  const TP earliest = previous + microseconds(250), latest = previous + microseconds(1500);
  EXPECT_EQ(WaitedTickDue(true, true, previous + microseconds(100), earliest, latest), earliest);
  EXPECT_EQ(WaitedTickDue(true, true, earliest, earliest, latest), earliest);
  EXPECT_EQ(WaitedTickDue(true, true, previous + microseconds(900), earliest, latest), previous + microseconds(900));
  EXPECT_EQ(WaitedTickDue(true, true, latest, earliest, latest), latest);
  EXPECT_EQ(WaitedTickDue(true, true, latest + microseconds(300), earliest, latest), latest);
  EXPECT_EQ(WaitedTickDue(true, false, previous + microseconds(900), earliest, latest), latest);
  EXPECT_EQ(WaitedTickDue(false, true, previous + microseconds(900), earliest, latest), latest);
}

// A loop behind the wall clock owes tick k from the end of its slot: tick 0 of a loop started at
// t0 is owed at t0 + 1 ms, so a tick run 1.2 ms after t0 as its first is 0.2 ms late, not 1.2.
GTEST_TEST(TickLatenessTest, ATickOwedByALoopBehindIsDueAtTheEndOfItsSlot) {
  using TP = std::chrono::steady_clock::time_point;
  using std::chrono::microseconds;
  const TP t0{microseconds(5'000)};
  EXPECT_EQ(OwedTickDue(t0, 0, microseconds(1000)), t0 + microseconds(1000));
  EXPECT_EQ(OwedTickDue(t0, 41, microseconds(1000)), t0 + microseconds(42'000));
  LatenessHistogram h;
  h.Add(std::chrono::duration_cast<std::chrono::nanoseconds>(t0 + microseconds(1200) - OwedTickDue(t0, 0, microseconds(1000))).count());
  EXPECT_DOUBLE_EQ(h.Snapshot().QuantileMs(1.0), 0.225);
}

// A demonstration whose p99 is beyond 1 ms is said, with what helps; at or under it, nothing.
GTEST_TEST(TickLatenessTest, LateTicksBeyondTheTargetAreSaidWithWhatHelps) {
  LatenessHistogram on_time, late, lost;
  for (int i = 0; i < 98; ++i) {
    on_time.Add(100 * kUs);
    late.Add(100 * kUs);
    lost.Add(100 * kUs);
  }
  for (int i = 0; i < 2; ++i) {
    on_time.Add(975 * kUs);  // its bin ends at 1.000 ms: on target
    late.Add(2400 * kUs);
    lost.Add(20'000 * kUs);
  }
  EXPECT_EQ(LatenessWarning(on_time.Snapshot(), false), "");
  EXPECT_EQ(LatenessWarning(LatenessCounts{}, false), "");
  const std::string normal = LatenessWarning(late.Snapshot(), false);
  EXPECT_NE(normal.find("late by up to 2.425 ms at p99"), std::string::npos) << normal;
  EXPECT_NE(normal.find("--tick-priority"), std::string::npos) << normal;
  const std::string rt = LatenessWarning(late.Snapshot(), true);
  EXPECT_NE(rt.find("fewer sessions or a lower --cpu-budget"), std::string::npos) << rt;
  EXPECT_EQ(rt.find("--tick-priority"), std::string::npos) << rt;
  const std::string beyond = LatenessWarning(lost.Snapshot(), false);
  EXPECT_NE(beyond.find("late by more than 10 ms"), std::string::npos) << beyond;
}

}  // namespace
}  // namespace virep::server
