#include "common/teach/runs.h"

#include <gtest/gtest.h>

#include "tests/utilities/states.h"

namespace virep::teach {
namespace {

std::vector<double> Times(size_t n, double dt) {
  std::vector<double> t(n);
  for (size_t i = 0; i < n; ++i) t[i] = dt * i;
  return t;
}

std::vector<contact::CompositeState> Expand(const std::vector<std::pair<std::string, int>>& spec) {
  std::vector<contact::CompositeState> out;
  for (const auto& [s, n] : spec) out.insert(out.end(), n, testing::State(s));
  return out;
}

std::string Join(const std::vector<Run>& runs) {
  std::string s;
  for (const auto& r : runs) s += (s.empty() ? "" : " | ") + r.state.ToString();
  return s;
}

GTEST_TEST(RunsTest, BuildRunsKeepsIndices) {
  const auto states = Expand({{"N", 3}, {"V/F,1", 2}, {"N", 1}});
  const auto runs = BuildRuns(states);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[1].first, 3);
  EXPECT_EQ(runs[1].last, 4);
  EXPECT_EQ(runs[2].length(), 1);
  // A run is stable when its state is (V/E is not: contact-states.md).
  EXPECT_TRUE(runs[1].stable);
  const auto unstable = BuildRuns(Expand({{"V/E,1", 2}, {"E/F,1 & V/E,2", 1}, {"E/F,1", 1}}));
  ASSERT_EQ(unstable.size(), 3u);
  EXPECT_FALSE(unstable[0].stable);
  EXPECT_FALSE(unstable[1].stable);
  EXPECT_TRUE(unstable[2].stable);
}

// Tremor flicker (A, B, A with B short) goes; a short run between different states stays
// (Table 1's E/F,4 lasts two samples); the first and last runs are never removed.
GTEST_TEST(RunsTest, FlickerRemovalKeepsRealShortStates) {
  const auto states = Expand({{"E/F,7", 100}, {"N", 30}, {"E/F,7", 20}, {"N", 500}, {"V/F,4", 200},
                              {"E/F,4", 20}, {"N", 300}, {"E/F,5", 5}, {"N", 5}, {"E/F,5", 400}});
  const auto t = Times(states.size(), 1e-3);
  const auto raw = BuildRuns(states);
  const auto clean = RemoveFlicker(raw, t, 0.1);
  EXPECT_EQ(Join(clean), "E/F,7 | N | V/F,4 | E/F,4 | N | E/F,5");
  // Shortest first: the 20-sample touch-back goes, so the lift-off starts at the first lift.
  EXPECT_EQ(clean[1].first, 100);
  // With no window nothing changes: the test above depends on the filter.
  EXPECT_EQ(RemoveFlicker(raw, t, 0.0).size(), raw.size());
  // A long B survives.
  const auto long_b = Expand({{"N", 100}, {"V/F,1", 150}, {"N", 100}});
  EXPECT_EQ(RemoveFlicker(BuildRuns(long_b),
                          Times(long_b.size(), 1e-3), 0.1)
                .size(),
            3u);
}

GTEST_TEST(RunsTest, AlternatingTremorCollapsesToOneChange) {
  // N ... then contact flickering on and off with growing duty, then steady contact.
  std::vector<std::pair<std::string, int>> spec = {{"N", 400}};
  for (int k = 0; k < 6; ++k) {
    spec.push_back({"V/F,4", 10 + 8 * k});
    spec.push_back({"N", 60 - 8 * k});
  }
  spec.push_back({"V/F,4", 400});
  const auto states = Expand(spec);
  const auto clean = RemoveFlicker(BuildRuns(states),
                                   Times(states.size(), 1e-3), 0.1);
  EXPECT_EQ(Join(clean), "N | V/F,4");
  EXPECT_EQ(clean[1].first, 400);  // the first touch, not a later one
}

// The rule's edges, with times exact in binary (0.5 s steps, a 5 s window): the first run is
// never flicker, however short, and a stretch after it starts Q at Q's first short run; a run
// lasting exactly the window is lasting (only shorter ones are flicker); of two equally short
// candidates A, B, A the earlier goes first.
GTEST_TEST(RunsTest, FlickerRuleEdges) {
  const double dt = 0.5, window = 5.0;
  const auto short_first = Expand({{"N", 2}, {"V/F,1", 2}, {"N", 2}, {"V/F,1", 40}});
  const auto a = RemoveFlicker(BuildRuns(short_first), Times(short_first.size(), dt), window);
  ASSERT_EQ(Join(a), "N | V/F,1");
  EXPECT_EQ(a[0].first, 0);
  EXPECT_EQ(a[1].first, 2);
  // N lasts exactly 5 s: a lift, not flicker; the 1.5 s touch before it is the flicker.
  const auto exact = Expand({{"N", 40}, {"V/F,1", 3}, {"N", 10}, {"V/F,1", 40}});
  const auto b = RemoveFlicker(BuildRuns(exact), Times(exact.size(), dt), window);
  ASSERT_EQ(Join(b), "N | V/F,1");
  EXPECT_EQ(b[1].first, 53);
  // Ties: A B A B C with B, A, B equally short: the first B goes, then nothing pairs.
  const auto ties = Expand({{"N", 40}, {"V/F,1", 3}, {"N", 3}, {"V/F,1", 3}, {"E/F,2", 40}});
  const auto c = RemoveFlicker(BuildRuns(ties), Times(ties.size(), dt), window);
  ASSERT_EQ(Join(c), "N | V/F,1 | E/F,2");
  EXPECT_EQ(c[1].first, 46);
  EXPECT_EQ(c[1].last, 48);
}

// The window boundary: a run lasts from its first sample to the next run's first (t[last + 1] -
// t[first]), so an 11-sample touch at 1 kHz lasts 11 ms and survives a 10.5 ms window while a
// 10-sample one (10 ms) is flicker.
GTEST_TEST(RunsTest, FlickerWindowBoundaryCountsTheWholeLastSample) {
  const auto keep = Expand({{"N", 100}, {"V/F,1", 11}, {"N", 100}});
  EXPECT_EQ(Join(RemoveFlicker(BuildRuns(keep), Times(keep.size(), 1e-3), 0.0105)), "N | V/F,1 | N");
  const auto drop = Expand({{"N", 100}, {"V/F,1", 10}, {"N", 100}});
  EXPECT_EQ(Join(RemoveFlicker(BuildRuns(drop), Times(drop.size(), 1e-3), 0.0105)), "N");
  // The last run lasts to its own last sample.
  const auto tail = Expand({{"N", 100}, {"V/F,1", 20}});
  EXPECT_EQ(RemoveFlicker(BuildRuns(tail), Times(tail.size(), 1e-3), 0.05).size(), 2u);
}

// Runs are typed: the same string on another face of the object is another run.
GTEST_TEST(RunsTest, AFaceChangeOnOneObjectStartsANewRun) {
  const contact::ContactKey a{contact::ContactClass::kVF, 4, contact::DloFeature::kV0, 1};
  contact::ContactKey b = a;
  b.feature = 2;
  const std::vector<contact::CompositeState> states = {contact::CompositeState({a}), contact::CompositeState({a}),
                                                       contact::CompositeState({b})};
  const auto runs = BuildRuns(states);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[1].first, 2);
  EXPECT_EQ(runs[0].state.ToString(), runs[1].state.ToString());
}

}  // namespace
}  // namespace virep::teach
