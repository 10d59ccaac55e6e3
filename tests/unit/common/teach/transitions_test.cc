#include "common/teach/transitions.h"

#include <gtest/gtest.h>

#include "tests/utilities/scenes.h"
#include "tests/utilities/states.h"

namespace virep::teach {
namespace {

using contact::ContactClass;
using contact::ContactKey;
using contact::DloFeature;
using testing::State;

// Objects 1..7 far apart; 3 and 4 are the two parts of one composed object.
const world::Scene& Cell() {
  static const world::Scene scene = testing::MakeScene(
      {testing::Box(1, {0.1, 0.1, 0.1}, {0, 0, 0}), testing::Box(2, {0.1, 0.1, 0.1}, {1, 0, 0}),
       testing::Box(3, {0.1, 0.1, 0.1}, {2, 0, 0}, "g"), testing::Box(4, {0.1, 0.1, 0.1}, {2.1, 0, 0}, "g"),
       testing::Box(5, {0.1, 0.1, 0.1}, {4, 0, 0}), testing::Box(6, {0.1, 0.1, 0.1}, {5, 0, 0}),
       testing::Box(7, {0.1, 0.1, 0.1}, {6, 0, 0})});
  return scene;
}

std::vector<Run> TypedRuns(const std::vector<contact::CompositeState>& states) {
  std::vector<Run> runs;
  long i = 0;
  for (const auto& s : states) {
    runs.push_back(Run{i, i + 9, s, s.stable()});
    i += 10;
  }
  return runs;
}

std::vector<Run> Runs(const std::vector<std::string>& states) {
  std::vector<contact::CompositeState> typed;
  for (const auto& s : states) typed.push_back(State(s));
  return TypedRuns(typed);
}

std::string Describe(const Transition& t) {
  return t.from.ToString() + (t.via ? " -> " + t.via->ToString() : "") + " -> " + t.to.ToString();
}

// Feature ids of the unit box of object 1: its top face, a top edge and the side face beyond
// it, a vertex of that edge, and an edge not on the top face.
struct BoxFeatures {
  int top{-1}, side{-1}, top_edge{-1}, vertex{-1}, bottom_edge{-1};
};
BoxFeatures Features() {
  const auto& poly = Cell().objects()[0].shape;
  BoxFeatures f;
  for (int i = 0; i < static_cast<int>(poly.faces().size()); ++i) {
    if (poly.faces()[i].normal.z() > 0.9) f.top = i;
  }
  for (int e = 0; e < static_cast<int>(poly.edges().size()); ++e) {
    const auto& ed = poly.edges()[e];
    const bool on_top = ed.f[0] == f.top || ed.f[1] == f.top;
    if (on_top && f.top_edge < 0) {
      f.top_edge = e;
      f.side = ed.f[0] == f.top ? ed.f[1] : ed.f[0];
      f.vertex = ed.v[0];
    } else if (!on_top && f.bottom_edge < 0 && poly.EdgeDirection(e).z() == 0.0) {
      f.bottom_edge = e;
    }
  }
  return f;
}

ContactKey Key(ContactClass cls, int feature, int object = 1) {
  return {cls, object, contact::IsVertexClass(cls) ? DloFeature::kV1 : DloFeature::kE, feature};
}

// The paper's Table 1 sequence gives 9 valid two-state transitions.
GTEST_TEST(TransitionsTest, Table1GivesNineValidTransitions) {
  const auto ts = ExtractTransitions(
      Runs({"E/F,7", "N", "V/F,4", "E/F,4", "N", "E/F,5", "E/F,5 & E/F,6", "V/F,1 & E/F,5 & E/F,6",
            "V/F,1 & E/F,5", "V/F,1 & E/F,2 & E/F,5"}),
      Cell());
  ASSERT_EQ(ts.size(), 9u);
  for (const auto& t : ts) EXPECT_TRUE(t.valid) << Describe(t) << ": " << t.note;
  EXPECT_EQ(Describe(ts[0]), "E/F,7 -> N");
  EXPECT_EQ(Describe(ts[2]), "V/F,4 -> E/F,4");
  ASSERT_EQ(ts[2].changes.size(), 1u);
  EXPECT_EQ(ts[2].changes[0].before_class(), ContactClass::kVF);
  EXPECT_EQ(ts[2].changes[0].after_class(), ContactClass::kEF);
  EXPECT_EQ(Describe(ts[7]), "V/F,1 & E/F,5 & E/F,6 -> V/F,1 & E/F,5");
  EXPECT_EQ(ts[7].changes[0].object_id, 6);
  EXPECT_FALSE(ts[7].changes[0].after.has_value());
  EXPECT_EQ(ts[5].first, 60);
}

// States keep the canonical order (F < E on one object), not an order of their own.
GTEST_TEST(TransitionsTest, StatesStayCanonical) {
  const auto ts = ExtractTransitions(Runs({"E/F,5 & E/E-2,5 & E/F,7", "E/F,5 & E/E-2,5 & E/F,7 & E/F,2"}), Cell());
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].from.ToString(), "E/F,5 & E/E-2,5 & E/F,7");
  EXPECT_EQ(ts[0].to.ToString(), "E/F,2 & E/F,5 & E/E-2,5 & E/F,7");
}

// contact-states.md S6: N, V/F, V/E, N gives N -> V/F and V/F -> V/E -> N (3 states).
GTEST_TEST(TransitionsTest, UnstableStateComposesAThreeStateTransition) {
  const auto ts = ExtractTransitions(Runs({"N", "V/F,3", "V/E,3", "N"}), Cell());
  ASSERT_EQ(ts.size(), 2u);
  EXPECT_EQ(Describe(ts[0]), "N -> V/F,3");
  EXPECT_EQ(Describe(ts[1]), "V/F,3 -> V/E,3 -> N");
  EXPECT_EQ(ts[1].first, 20);
  EXPECT_EQ(ts[1].to_first, 30);
  EXPECT_EQ(ts[1].first_step_changes, 1u);
}

GTEST_TEST(TransitionsTest, MissedIntermediateIsInserted) {
  // V/F -> E/E-2 is not an edge: the unstable V/E between them was missed.
  const auto ts = ExtractTransitions(Runs({"V/F,3", "E/E-2,3"}), Cell());
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_TRUE(ts[0].valid);
  EXPECT_EQ(Describe(ts[0]), "V/F,3 -> V/E,3 -> E/E-2,3");
  EXPECT_NE(ts[0].note.find("inserted"), std::string::npos);
}

GTEST_TEST(TransitionsTest, SimultaneousChangesOnDifferentObjectsAreSplit) {
  const auto ts = ExtractTransitions(Runs({"E/F,5", "V/F,1 & E/F,2"}), Cell());
  ASSERT_EQ(ts.size(), 3u);
  EXPECT_EQ(Describe(ts[0]), "E/F,5 -> N");
  EXPECT_EQ(Describe(ts[1]), "N -> V/F,1");
  EXPECT_EQ(Describe(ts[2]), "V/F,1 -> V/F,1 & E/F,2");
  for (const auto& t : ts) EXPECT_NE(t.note.find("split"), std::string::npos);
}

// Parts of one composed object touched at the same moment are one contact event.
GTEST_TEST(TransitionsTest, SimultaneousChangesWithinOneGroupAreOneEvent) {
  const auto ts = ExtractTransitions(Runs({"N", "E/F,3 & E/F,4", "N"}), Cell());
  ASSERT_EQ(ts.size(), 2u);
  EXPECT_EQ(Describe(ts[0]), "N -> E/F,3 & E/F,4");
  EXPECT_EQ(ts[0].changes.size(), 2u);
  EXPECT_TRUE(ts[0].note.empty()) << ts[0].note;
  EXPECT_EQ(Describe(ts[1]), "E/F,3 & E/F,4 -> N");
  // The same change on two objects of no common group is split, and says so.
  const auto two = ExtractTransitions(Runs({"N", "E/F,1 & E/F,2"}), Cell());
  ASSERT_EQ(two.size(), 2u);
  for (const auto& t : two) EXPECT_NE(t.note.find("split"), std::string::npos) << t.note;
}

GTEST_TEST(TransitionsTest, ImpossibleChangeIsFlagged) {
  // V/F -> E/V on one object: no edge and no single unstable state between them.
  const auto ts = ExtractTransitions(Runs({"V/F,3", "E/V,3"}), Cell());
  ASSERT_FALSE(ts.empty());
  bool flagged = false;
  for (const auto& t : ts) flagged |= !t.valid;
  EXPECT_TRUE(flagged);
}

// Every edge of contact-states.md §3.1 both ways, and no other pair.
GTEST_TEST(TransitionsTest, GraphHasExactlyTheDesignedEdgesBothWays) {
  using C = ContactClass;
  const MaybeClass N = std::nullopt;
  const std::vector<std::pair<MaybeClass, MaybeClass>> edges = {
      {N, C::kVF},         {N, C::kEF},         {N, C::kEE2},        {C::kVF, C::kEF},    {C::kEF, C::kEE2},
      {C::kVF, C::kVE},    {C::kVE, N},         {C::kVE, C::kEE2},   {C::kVE, C::kEE1},   {C::kVE, C::kVV},
      {C::kVV, C::kEV},    {C::kEE2, C::kEV},   {C::kEV, N},         {C::kEF, C::kEE1},   {C::kEE1, N},
      {C::kEE1, C::kEV},   {N, C::kVV},         {C::kEE2, C::kEE1}};
  const std::vector<MaybeClass> all = {N, C::kVF, C::kVE, C::kVV, C::kEF, C::kEE1, C::kEE2, C::kEV};
  int adjacent = 0;
  for (const MaybeClass& a : all) {
    for (const MaybeClass& b : all) {
      const bool expected = std::any_of(edges.begin(), edges.end(), [&](const auto& e) {
        return (e.first == a && e.second == b) || (e.first == b && e.second == a);
      });
      EXPECT_EQ(ClassesAdjacent(a, b), expected)
          << (a ? contact::ClassName(*a) : "N") << " - " << (b ? contact::ClassName(*b) : "N");
      adjacent += expected;
    }
  }
  EXPECT_EQ(adjacent, 2 * static_cast<int>(edges.size()));
  EXPECT_EQ(MissedIntermediate(C::kVF, C::kEE2), C::kVE);
  EXPECT_EQ(MissedIntermediate(C::kEE2, C::kEE2), C::kEV);
  // The rule over every non-adjacent pair: the intermediate is adjacent to both ends, the same
  // either way round, and keeps the DLO feature when one can (a tip, V, if either end is a
  // tip class; else a body, E); none is given only when no single class lies between.
  const std::vector<C> mids = {C::kVE, C::kVV, C::kEE1, C::kEV};
  for (const MaybeClass& a : all) {
    for (const MaybeClass& b : all) {
      if (ClassesAdjacent(a, b)) continue;
      const std::string pair = std::string(a ? contact::ClassName(*a) : "N") + " - " + (b ? contact::ClassName(*b) : "N");
      const MaybeClass m = MissedIntermediate(a, b);
      EXPECT_EQ(m, MissedIntermediate(b, a)) << pair;
      std::vector<C> between;
      for (C c : mids) {
        if (ClassesAdjacent(a, c) && ClassesAdjacent(c, b)) between.push_back(c);
      }
      if (between.empty()) {
        EXPECT_FALSE(m.has_value()) << pair;
        continue;
      }
      ASSERT_TRUE(m.has_value()) << pair;
      EXPECT_TRUE(ClassesAdjacent(a, *m) && ClassesAdjacent(*m, b)) << pair;
      const bool tip = (a && contact::IsVertexClass(*a)) || (b && contact::IsVertexClass(*b));
      const bool kept_possible = std::any_of(between.begin(), between.end(), [&](C c) { return contact::IsVertexClass(c) == tip; });
      if (kept_possible) {
        EXPECT_EQ(contact::IsVertexClass(*m), tip) << pair;
      }
    }
  }
}

// A direct edge never gets an intermediate: N -> E/E-1 -> N is one 3-state transition.
GTEST_TEST(TransitionsTest, DirectEdgesInsertNothing) {
  const auto ts = ExtractTransitions(Runs({"N", "E/E-1,2", "N"}), Cell());
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(Describe(ts[0]), "N -> E/E-1,2 -> N");
  EXPECT_TRUE(ts[0].note.empty()) << ts[0].note;
}

GTEST_TEST(TransitionsTest, FeatureIncidence) {
  const BoxFeatures f = Features();
  const auto& poly = Cell().objects()[0].shape;
  EXPECT_TRUE(FeaturesIncident(poly, Key(ContactClass::kVF, f.top), Key(ContactClass::kVE, f.top_edge)));
  EXPECT_FALSE(FeaturesIncident(poly, Key(ContactClass::kVF, f.top), Key(ContactClass::kVE, f.bottom_edge)));
  EXPECT_TRUE(FeaturesIncident(poly, Key(ContactClass::kEE2, f.top_edge), Key(ContactClass::kEV, f.vertex)));
  // Both ends of an edge are on it, a vertex of the bottom edge is not (either order).
  const auto& edge = poly.edges()[f.top_edge];
  EXPECT_TRUE(FeaturesIncident(poly, Key(ContactClass::kEE2, f.top_edge), Key(ContactClass::kEV, edge.v[1])));
  EXPECT_TRUE(FeaturesIncident(poly, Key(ContactClass::kEV, edge.v[1]), Key(ContactClass::kEE2, f.top_edge)));
  const auto& bottom = poly.edges()[f.bottom_edge];
  for (int v : bottom.v) {
    EXPECT_FALSE(FeaturesIncident(poly, Key(ContactClass::kEE2, f.top_edge), Key(ContactClass::kEV, v)));
    // Face and vertex: the top face's vertices are on it, the bottom edge's are not.
    EXPECT_FALSE(FeaturesIncident(poly, Key(ContactClass::kVF, f.top), Key(ContactClass::kEV, v)));
  }
  for (int v : poly.faces()[f.top].vertices) {
    EXPECT_TRUE(FeaturesIncident(poly, Key(ContactClass::kVF, f.top), Key(ContactClass::kEV, v)));
    EXPECT_TRUE(FeaturesIncident(poly, Key(ContactClass::kEV, v), Key(ContactClass::kVF, f.top)));
  }
  EXPECT_TRUE(FeaturesIncident(poly, Key(ContactClass::kVF, f.top), Key(ContactClass::kEF, f.top)));
  EXPECT_FALSE(FeaturesIncident(poly, Key(ContactClass::kVF, f.top), Key(ContactClass::kEF, f.side)));
  EXPECT_TRUE(FeaturesIncident(poly, Key(ContactClass::kVF, f.top), Key(ContactClass::kEF, -1)));
}

// A change of face on one object (V/F on f -> V/F on f') is a transition through the V/E of the
// shared edge, and it names that edge; the strings alone would show no change at all.
GTEST_TEST(TransitionsTest, FaceChangeOnOneObjectIsATransitionThroughTheSharedEdge) {
  const BoxFeatures f = Features();
  const auto ts = ExtractTransitions(TypedRuns({contact::CompositeState({Key(ContactClass::kVF, f.top)}),
                                           contact::CompositeState({Key(ContactClass::kVF, f.side)})}),
                                     Cell());
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_TRUE(ts[0].valid) << ts[0].note;
  EXPECT_EQ(Describe(ts[0]), "V/F,1 -> V/E,1 -> V/F,1");
  ASSERT_TRUE(ts[0].via.has_value());
  EXPECT_EQ(ts[0].via->items()[0].feature, f.top_edge);
}

// V/F(f) -> V/E(e) with e not on the boundary of f is flagged.
GTEST_TEST(TransitionsTest, NonIncidentFeaturesAreFlagged) {
  const BoxFeatures f = Features();
  const auto ts = ExtractTransitions(TypedRuns({contact::CompositeState({Key(ContactClass::kVF, f.top)}),
                                           contact::CompositeState({Key(ContactClass::kVE, f.bottom_edge)}),
                                           contact::CompositeState()}),
                                     Cell());
  ASSERT_FALSE(ts.empty());
  EXPECT_FALSE(ts[0].valid);
  EXPECT_NE(ts[0].note.find("not incident"), std::string::npos) << ts[0].note;
  // The same sequence over the top face's own edge is valid.
  const auto ok = ExtractTransitions(TypedRuns({contact::CompositeState({Key(ContactClass::kVF, f.top)}),
                                           contact::CompositeState({Key(ContactClass::kVE, f.top_edge)}),
                                           contact::CompositeState()}),
                                     Cell());
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_TRUE(ok[0].valid) << ok[0].note;
}

}  // namespace
}  // namespace virep::teach
