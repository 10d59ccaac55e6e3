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
