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

}  // namespace
}  // namespace virep::server
