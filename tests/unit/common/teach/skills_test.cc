#include "common/teach/skills.h"

#include <gtest/gtest.h>

namespace virep::teach {
namespace {

using C = contact::ContactClass;

ContactChange Ch(std::optional<C> before, std::optional<C> after, int object = 4) {
  const auto key = [&](std::optional<C> c) -> std::optional<contact::ContactKey> {
    if (!c) return std::nullopt;
    return contact::ContactKey{*c, object, contact::IsVertexClass(*c) ? contact::DloFeature::kV1 : contact::DloFeature::kE, -1};
  };
  return {object, key(before), key(after)};
}

// first_step: how many changes belong to the first step (the rest to the second).
Transition T(std::vector<ContactChange> changes, size_t first_step = 0) {
  Transition t;
  t.first_step_changes = first_step ? first_step : changes.size();
  t.changes = std::move(changes);
  return t;
}

const std::optional<C> N = std::nullopt;

GTEST_TEST(SkillForTest, TwoStateTransitions) {
  EXPECT_EQ(SkillFor(T({Ch(N, C::kVF)})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(N, C::kEF)})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(N, C::kEE2)})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, N)})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, N)})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, N)})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kEF)})), "LayDown");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, C::kVF)})), "LiftUp");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, C::kEE2)})), "MoveToEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kEF)})), "LayDown");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kEE1)})), "ChangeContact");
  EXPECT_EQ(SkillFor(T({})), "TransferTo");
}

GTEST_TEST(SkillForTest, ThreeStateTransitions) {
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kVE), Ch(C::kVE, N)}, 1)), "MoveToEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kVE), Ch(C::kVE, C::kVF)}, 1)), "MoveAroundEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kVE), Ch(C::kVE, C::kEE2)}, 1)), "DrawOverEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kVE), Ch(C::kVE, N)}, 1)), "PullOffEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kVE), Ch(C::kVE, C::kVF)}, 1)), "PullOffEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kEV), Ch(C::kEV, C::kEE2)}, 1)), "SlideAlongEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kEV), Ch(C::kEV, N)}, 1)), "SlideAlongEdge");
  EXPECT_EQ(SkillFor(T({Ch(N, C::kVE), Ch(C::kVE, C::kVF)}, 1)), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, C::kEE1), Ch(C::kEE1, N)}, 1)), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, C::kEE1), Ch(C::kEE1, C::kEF)}, 1)), "ChangeContact");
}

// A group event: both parts touched (or left) at once is one EstablishContact (ReleaseContact).
GTEST_TEST(SkillForTest, GroupEvents) {
  EXPECT_EQ(SkillFor(T({Ch(N, C::kEF, 3), Ch(N, C::kEF, 4)})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, N, 3), Ch(C::kEF, N, 4)})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, N, 3), Ch(N, C::kEF, 4)})), "ChangeContact");
}

}  // namespace
}  // namespace virep::teach
