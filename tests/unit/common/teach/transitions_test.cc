#include "common/teach/transitions.h"

#include <gtest/gtest.h>

namespace virep::teach {
namespace {

std::vector<Run> Runs(const std::vector<std::string>& states) {
  std::vector<Run> runs;
  long i = 0;
  for (const auto& s : states) {
    const bool stable = s.find("V/E") == std::string::npos && s.find("E/E-1") == std::string::npos &&
                        s.find("V/V") == std::string::npos && s.find("E/V") == std::string::npos;
    runs.push_back(Run{i, i + 9, s, stable});
    i += 10;
  }
  return runs;
}

std::string Describe(const Transition& t) {
  return t.from + (t.via ? " -> " + *t.via : "") + " -> " + t.to;
}

// The paper's Table 1 sequence gives 9 valid two-state transitions.
GTEST_TEST(TransitionsTest, Table1GivesNineValidTransitions) {
  const auto ts = ExtractTransitions(
      Runs({"E/F,7", "N", "V/F,4", "E/F,4", "N", "E/F,5", "E/F,5 & E/F,6", "V/F,1 & E/F,5 & E/F,6",
            "V/F,1 & E/F,5", "V/F,1 & E/F,2 & E/F,5"}));
  ASSERT_EQ(ts.size(), 9u);
  for (const auto& t : ts) EXPECT_TRUE(t.valid) << Describe(t) << ": " << t.note;
  EXPECT_EQ(Describe(ts[0]), "E/F,7 -> N");
  EXPECT_EQ(Describe(ts[2]), "V/F,4 -> E/F,4");
  EXPECT_EQ(ts[2].changes.size(), 1u);
  EXPECT_EQ(ts[2].changes[0].before, "V/F");
  EXPECT_EQ(ts[2].changes[0].after, "E/F");
  EXPECT_EQ(Describe(ts[7]), "V/F,1 & E/F,5 & E/F,6 -> V/F,1 & E/F,5");
  EXPECT_EQ(ts[7].changes[0].object_id, 6);
  EXPECT_EQ(ts[7].changes[0].after, "");
  EXPECT_EQ(ts[5].first, 60);
}

// contact-states.md S6: N, V/F, V/E, N gives N -> V/F and V/F -> V/E -> N (3 states).
GTEST_TEST(TransitionsTest, UnstableStateComposesAThreeStateTransition) {
  const auto ts = ExtractTransitions(Runs({"N", "V/F,3", "V/E,3", "N"}));
  ASSERT_EQ(ts.size(), 2u);
  EXPECT_EQ(Describe(ts[0]), "N -> V/F,3");
  EXPECT_EQ(Describe(ts[1]), "V/F,3 -> V/E,3 -> N");
  EXPECT_EQ(ts[1].first, 20);
  EXPECT_EQ(ts[1].to_first, 30);
}

GTEST_TEST(TransitionsTest, MissedIntermediateIsInserted) {
  // V/F -> E/E-2 is not an edge: the unstable V/E between them was missed.
  const auto ts = ExtractTransitions(Runs({"V/F,3", "E/E-2,3"}));
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_TRUE(ts[0].valid);
  EXPECT_EQ(Describe(ts[0]), "V/F,3 -> V/E,3 -> E/E-2,3");
  EXPECT_NE(ts[0].note.find("inserted"), std::string::npos);
}

GTEST_TEST(TransitionsTest, SimultaneousChangesAreSplit) {
  const auto ts = ExtractTransitions(Runs({"E/F,5", "V/F,1 & E/F,2"}));
  ASSERT_EQ(ts.size(), 3u);
  EXPECT_EQ(Describe(ts[0]), "E/F,5 -> N");
  EXPECT_EQ(Describe(ts[1]), "N -> V/F,1");
  EXPECT_EQ(Describe(ts[2]), "V/F,1 -> V/F,1 & E/F,2");
  for (const auto& t : ts) EXPECT_NE(t.note.find("split"), std::string::npos);
}

GTEST_TEST(TransitionsTest, ImpossibleChangeIsFlagged) {
  // V/F -> E/V on one object: no edge and no single unstable state between them.
  const auto ts = ExtractTransitions(Runs({"V/F,3", "E/V,3"}));
  ASSERT_FALSE(ts.empty());
  bool flagged = false;
  for (const auto& t : ts) flagged |= !t.valid;
  EXPECT_TRUE(flagged);
}

GTEST_TEST(TransitionsTest, GraphAdjacency) {
  EXPECT_TRUE(ClassesAdjacent("N", "V/F"));
  EXPECT_TRUE(ClassesAdjacent("E/F", "V/F"));
  EXPECT_TRUE(ClassesAdjacent("E/E-2", "E/E-1"));
  EXPECT_FALSE(ClassesAdjacent("V/F", "E/E-2"));
  EXPECT_EQ(MissedIntermediate("V/F", "E/E-2").value_or(""), "V/E");
}

}  // namespace
}  // namespace virep::teach
