#include "common/contact/composite.h"

#include <algorithm>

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


// The absorption rule over every pair of the box's features: a body contact on an edge or a
// vertex next to one on a face or an edge (adjacent segments, one object) is absorbed exactly
// when its feature bounds the other's, i.e. the other's faces are a proper subset of its own
// (an edge has its two faces, a vertex the faces around it; computed here from the faces'
// vertex loops).
GTEST_TEST(ComposeTest, AFeatureIsAbsorbedExactlyByWhatItBounds) {
  const world::Scene scene = ThreeBoxes();
  const auto& box = scene.objects()[0].shape;
  auto faces_of = [&](FeatureKind kind, int feature) {
    std::vector<int> out;
    if (kind == FeatureKind::kFace) return std::vector<int>{feature};
    if (kind == FeatureKind::kEdge) return std::vector<int>{box.edges()[feature].f[0], box.edges()[feature].f[1]};
    for (int f = 0; f < static_cast<int>(box.faces().size()); ++f) {
      const auto& vs = box.faces()[f].vertices;
      if (std::find(vs.begin(), vs.end(), feature) != vs.end()) out.push_back(f);
    }
    return out;
  };
  auto proper_subset = [](std::vector<int> a, std::vector<int> b) {  // a within b, a != b
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    return a.size() < b.size() && std::includes(b.begin(), b.end(), a.begin(), a.end());
  };
  auto cls = [](FeatureKind k) {
    return k == FeatureKind::kFace ? ContactClass::kEF : k == FeatureKind::kEdge ? ContactClass::kEE2 : ContactClass::kEV;
  };
  int absorbed = 0, pairs = 0;
  for (FeatureKind ka : {FeatureKind::kEdge, FeatureKind::kVertex}) {
    const int na = ka == FeatureKind::kEdge ? static_cast<int>(box.edges().size()) : static_cast<int>(box.vertices().size());
    for (int a = 0; a < na; ++a) {
      for (FeatureKind kb : {FeatureKind::kFace, FeatureKind::kEdge}) {
        const int nb = kb == FeatureKind::kFace ? static_cast<int>(box.faces().size()) : static_cast<int>(box.edges().size());
        for (int b = 0; b < nb; ++b) {
          if (ka == kb && a == b) continue;
          const bool expected = ka != kb && proper_subset(faces_of(kb, b), faces_of(ka, a));
          for (const bool a_first : {true, false}) {  // either order of the input
            std::vector<SingleContact> in = {Make(0, 5, DloFeature::kE, kb, b, cls(kb), 0),
                                             Make(0, 5, DloFeature::kE, ka, a, cls(ka), 1)};
            if (a_first) std::swap(in[0], in[1]);
            const ContactState s = Compose(scene, in);
            ASSERT_EQ(s.contacts.size(), expected ? 1u : 2u) << int(ka) << " " << a << " / " << int(kb) << " " << b;
            if (expected) {
              EXPECT_EQ(s.contacts[0].feature, b);
            }
          }
          absorbed += expected;
          ++pairs;
        }
      }
    }
  }
  EXPECT_EQ(absorbed, 12 * 2 + 8 * 3 + 8 * 3);  // edge: its 2 faces; vertex: 3 faces, 3 edges
  EXPECT_GT(pairs, 300);
}

// Absorbed contacts absorb nothing: a vertex next to an edge that a face beyond absorbed
// stays (it is compared with what is left, and the face is not on an adjacent segment).
GTEST_TEST(ComposeTest, AnAbsorbedContactAbsorbsNothing) {
  const world::Scene scene = ThreeBoxes();
  const auto& box = scene.objects()[0].shape;
  const int face = 5, edge = box.faces()[face].edges[0], vertex = box.edges()[edge].v[0];
  const ContactState s = Compose(scene, {Make(0, 5, DloFeature::kE, FeatureKind::kFace, face, ContactClass::kEF, 0),
                                         Make(0, 5, DloFeature::kE, FeatureKind::kEdge, edge, ContactClass::kEE2, 1),
                                         Make(0, 5, DloFeature::kE, FeatureKind::kVertex, vertex, ContactClass::kEV, 2)});
  EXPECT_EQ(s.ToString(), "E/F,5 & E/V,5");
}

}  // namespace
}  // namespace virep::contact
