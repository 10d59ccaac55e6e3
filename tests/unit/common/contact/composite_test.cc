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

GTEST_TEST(ComposeTest, EndVertexAbsorbedByBodyOnAdjacentSegmentAndDuplicatesRemoved) {
  const world::Scene scene = ThreeBoxes();
  ContactState s = Compose(scene, {Make(0, 5, DloFeature::kV0, FeatureKind::kFace, 5, ContactClass::kVF, 0),
                                   Make(0, 5, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, 1),
                                   Make(0, 5, DloFeature::kE, FeatureKind::kFace, 5, ContactClass::kEF, 2)});
  EXPECT_EQ(s.ToString(), "E/F,5");
}

GTEST_TEST(ParseStateStringTest, AcceptsCanonicalRejectsGarbage) {
  std::vector<std::pair<std::string, int>> items;
  ASSERT_TRUE(ParseStateString("V/F,1 & E/E-2,5 & E/F,12", &items));
  ASSERT_EQ(items.size(), 3u);
  EXPECT_EQ(items[1].first, "E/E-2");
  EXPECT_EQ(items[2].second, 12);
  EXPECT_TRUE(ParseStateString("N", &items));
  EXPECT_TRUE(items.empty());
  for (const char* bad : {"", "X/F,1", "V/F,", "V/F,a", "V/F,1 &E/F,2", "V/F 1"}) {
    EXPECT_FALSE(ParseStateString(bad, &items)) << bad;
  }
}

}  // namespace
}  // namespace virep::contact
