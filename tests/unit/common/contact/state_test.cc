#include "common/contact/state.h"

#include <random>

#include <gtest/gtest.h>

namespace virep::contact {
namespace {

ContactKey K(ContactClass cls, int object, int feature = kUnknownFeature) {
  return {cls, object, IsVertexClass(cls) ? DloFeature::kV0 : DloFeature::kE, feature};
}

GTEST_TEST(StateTest, CanonicalOrderIsVFirstThenObjectThenFaceEdgeVertexThenFeature) {
  const CompositeState s({K(ContactClass::kEE2, 5, 3), K(ContactClass::kEF, 7, 1), K(ContactClass::kEF, 5, 9),
                          K(ContactClass::kVF, 9, 0), K(ContactClass::kEF, 5, 2), K(ContactClass::kEV, 5, 0)});
  EXPECT_EQ(s.ToString(), "V/F,9 & E/F,5 & E/F,5 & E/E-2,5 & E/V,5 & E/F,7");
  EXPECT_EQ(s.items()[1].feature, 2);  // Same class and object: by feature id.
  EXPECT_EQ(s.items()[2].feature, 9);
  EXPECT_EQ(CompositeState().ToString(), "N");
  EXPECT_TRUE(CompositeState().stable());
  EXPECT_FALSE(CompositeState({K(ContactClass::kEE1, 1)}).stable());
}

GTEST_TEST(StateTest, FeatureIdsMakeStatesDifferentThatPrintAlike) {
  const CompositeState a({K(ContactClass::kVF, 4, 1)}), b({K(ContactClass::kVF, 4, 2)});
  EXPECT_NE(a, b);
  EXPECT_EQ(a.ToString(), b.ToString());
  EXPECT_EQ(a.WithoutFeatures(), b.WithoutFeatures());
}

GTEST_TEST(StateTest, ParseAcceptsAnyOrderAndRendersCanonically) {
  auto s = ParseState("E/E-2,5 & E/F,5 & V/F,1 & E/F,12");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->ToString(), "V/F,1 & E/F,5 & E/E-2,5 & E/F,12");
  auto n = ParseState("N");
  ASSERT_TRUE(n.ok());
  EXPECT_TRUE(n->empty());
}

GTEST_TEST(StateTest, ParseRejectsGarbageWithTheOffendingItem) {
  for (const char* bad : {"", "X/F,1", "V/F,", "V/F,a", "V/F,1 &E/F,2", "V/F 1", "V/F,0", "V/F,-3",
                          "V/F,99999999999", "V/F,1 & ", "N & V/F,1", "V/F,1x"}) {
    auto r = ParseState(bad);
    EXPECT_FALSE(r.ok()) << bad;
  }
  auto r = ParseState("V/F,1 & Q/Z,2");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("'Q/Z'"), std::string::npos) << r.status().message();
  const std::string huge(100000, 'x');
  auto h = ParseState(huge + ",1");
  ASSERT_FALSE(h.ok());
  EXPECT_LT(h.status().message().size(), 200u);  // Quotes a bounded excerpt.
}

// Property: for random states, render is in canonical order and parse(render(s)) is s without
// what strings cannot carry (feature ids, which end of the DLO).
GTEST_TEST(StateTest, ParseOfRenderIsIdentityOnRandomStates) {
  std::mt19937 rng(42);
  constexpr ContactClass kClasses[] = {ContactClass::kVF, ContactClass::kVE, ContactClass::kVV, ContactClass::kEF,
                                       ContactClass::kEE1, ContactClass::kEE2, ContactClass::kEV};
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<ContactKey> items;
    const int n = std::uniform_int_distribution<int>(0, 6)(rng);
    for (int i = 0; i < n; ++i) {
      const ContactClass cls = kClasses[std::uniform_int_distribution<int>(0, 6)(rng)];
      ContactKey k = K(cls, std::uniform_int_distribution<int>(1, 12)(rng),
                       std::uniform_int_distribution<int>(0, 9)(rng));
      if (IsVertexClass(cls) && rng() % 2) k.dlo = DloFeature::kV1;
      items.push_back(k);
    }
    const CompositeState s(items);
    for (size_t i = 1; i < s.items().size(); ++i) {
      EXPECT_FALSE(CanonicalLess(s.items()[i], s.items()[i - 1]));
      const bool v_prev = IsVertexClass(s.items()[i - 1].cls), v = IsVertexClass(s.items()[i].cls);
      EXPECT_TRUE(v_prev || !v) << s.ToString();  // V contacts first.
      if (v_prev == v) {
        EXPECT_LE(s.items()[i - 1].object_id, s.items()[i].object_id) << s.ToString();
      }
    }
    auto parsed = ParseState(s.ToString());
    ASSERT_TRUE(parsed.ok()) << s.ToString();
    EXPECT_EQ(*parsed, s.WithoutFeatures()) << s.ToString();
    EXPECT_EQ(parsed->ToString(), s.ToString());
  }
}

}  // namespace
}  // namespace virep::contact
