#include "common/contact/composite.h"

#include <gtest/gtest.h>

#include "tests/utilities/scenes.h"

namespace virep::contact {
namespace {

SingleContact Make(int object_index, int id, DloFeature dlo, FeatureKind kind, int feature,
                   ContactClass cls, int segment = 0) {
  SingleContact c;
  c.object_index = object_index;
  c.object_id = id;
  c.dlo = dlo;
  c.kind = kind;
  c.feature = feature;
  c.cls = cls;
  c.segment = segment;
  return c;
}

world::Scene ThreeBoxes() {
  return testing::MakeScene({testing::Box(5, {0.1, 0.1, 0.1}, {0, 0, 0}),
                             testing::Box(2, {0.1, 0.1, 0.1}, {1, 0, 0}),
                             testing::Box(1, {0.1, 0.1, 0.1}, {2, 0, 0})});
}

// V contacts first, then object id, then F < E < V.
GTEST_TEST(ComposeTest, CanonicalOrder) {
  const world::Scene scene = ThreeBoxes();
  ContactState s = Compose(scene, {Make(0, 5, DloFeature::kE, FeatureKind::kFace, 1, ContactClass::kEF),
                                   Make(1, 2, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF),
                                   Make(2, 1, DloFeature::kV0, FeatureKind::kFace, 0, ContactClass::kVF)});
  EXPECT_EQ(s.ToString(), "V/F,1 & E/F,2 & E/F,5");
  EXPECT_TRUE(s.stable());
  EXPECT_EQ(Compose(scene, {}).ToString(), "N");
}

GTEST_TEST(ComposeTest, EdgeOfAFaceOnAnAdjacentSegmentIsAbsorbed) {
  const world::Scene scene = ThreeBoxes();
  const auto& box = scene.objects()[0].shape;
  // Find an edge of face 5 (top).
  const int edge = box.faces()[5].edges[0];
  ContactState s = Compose(scene, {Make(0, 5, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, 0),
                                   Make(0, 5, DloFeature::kE, FeatureKind::kEdge, edge, ContactClass::kEE2, 1)});
  EXPECT_EQ(s.ToString(), "E/F,5");
  // Not on adjacent segments: both stay.
  ContactState far = Compose(scene, {Make(0, 5, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, 0),
                                     Make(0, 5, DloFeature::kE, FeatureKind::kEdge, edge, ContactClass::kEE2, 3)});
  EXPECT_EQ(far.ToString(), "E/F,5 & E/E-2,5");
  EXPECT_TRUE(far.stable());
  // Two faces of one object: both kept (draped).
  ContactState draped = Compose(scene, {Make(0, 5, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, 0),
                                        Make(0, 5, DloFeature::kE, FeatureKind::kFace, 1, ContactClass::kEF, 1)});
  EXPECT_EQ(draped.ToString(), "E/F,5 & E/F,5");
  // An unstable member makes the composite unstable.
  ContactState unstable = Compose(scene, {Make(0, 5, DloFeature::kV0, FeatureKind::kEdge, edge, ContactClass::kVE)});
  EXPECT_FALSE(unstable.stable());
}

// The rule, whatever the input order and however many other contacts lie around: an edge
// contact on segment k is absorbed by a face it bounds on segment k-1, k or k+1 of the same
// object, not by one two segments away nor by the same face of another object.
GTEST_TEST(ComposeTest, AbsorptionLooksAtBothNeighbouringSegmentsInAnyInputOrder) {
  const world::Scene scene = ThreeBoxes();
  const int edge = scene.objects()[0].shape.faces()[5].edges[0];
  constexpr int k = 20;
  for (int offset = -2; offset <= 2; ++offset) {
    for (bool edge_first : {true, false}) {
      std::vector<SingleContact> cs;
      // Body contacts of a cable lying on box 2 (object 1), around and between the two.
      for (int j = 0; j < 40; ++j) cs.push_back(Make(1, 2, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, j));
      const SingleContact e = Make(0, 5, DloFeature::kE, FeatureKind::kEdge, edge, ContactClass::kEE2, k);
      const SingleContact f = Make(0, 5, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, k + offset);
      cs.insert(cs.begin() + 17, edge_first ? e : f);
      cs.insert(cs.begin() + 31, edge_first ? f : e);
      const std::string expected = std::abs(offset) <= 1 ? "E/F,2 & E/F,5" : "E/F,2 & E/F,5 & E/E-2,5";
      EXPECT_EQ(Compose(scene, cs).ToString(), expected) << "face at k" << offset << (edge_first ? ", edge first" : "");
    }
  }
}

GTEST_TEST(ComposeTest, EndVertexAbsorbedByBodyOnAdjacentSegmentAndDuplicatesRemoved) {
  const world::Scene scene = ThreeBoxes();
  ContactState s = Compose(scene, {Make(0, 5, DloFeature::kV0, FeatureKind::kFace, 5, ContactClass::kVF, 0),
                                   Make(0, 5, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, 1),
                                   Make(0, 5, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, 2)});
  EXPECT_EQ(s.ToString(), "E/F,5");
}

// The allocation-free formatter writes what ToString() does, and cuts with '~' when short of room.
GTEST_TEST(FormatStateTest, MatchesToStringAndCutsVisibly) {
  const world::Scene scene = ThreeBoxes();
  const ContactState s = Compose(scene, {Make(0, 1, DloFeature::kV0, FeatureKind::kFace, 0, ContactClass::kVF, 0),
                                         Make(1, 2, DloFeature::kE, FeatureKind::kFace, 1, ContactClass::kEF, 1),
                                         Make(2, 5, DloFeature::kE, FeatureKind::kFace, 2, ContactClass::kEF, 2)});
  char buf[64];
  EXPECT_EQ(FormatState(s, buf, sizeof(buf)), s.ToString().size());
  EXPECT_EQ(std::string(buf), s.ToString());
  char small[10];
  FormatState(s, small, sizeof(small));
  EXPECT_EQ(std::string(small), "V/F,1 & ~");
  FormatState(ContactState{}, buf, sizeof(buf));
  EXPECT_EQ(std::string(buf), "N");
}

}  // namespace
}  // namespace virep::contact
