#include "common/teach/skills.h"

#include <gtest/gtest.h>

namespace virep::teach {
namespace {

Transition T(std::vector<ContactChange> changes) {
  Transition t;
  t.changes = std::move(changes);
  return t;
}

GTEST_TEST(SkillForTest, MapsTransitionClassesToSkills) {
  EXPECT_EQ(SkillFor(T({{4, "", "V/F"}})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({{7, "E/F", ""}})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({{4, "V/F", "E/F"}})), "LayDown");
  EXPECT_EQ(SkillFor(T({{4, "E/F", "V/F"}})), "LiftUp");
  EXPECT_EQ(SkillFor(T({{4, "E/F", "E/E-2"}})), "MoveToEdge");
  EXPECT_EQ(SkillFor(T({{4, "E/E-2", "E/F"}})), "LayDown");
  EXPECT_EQ(SkillFor(T({{4, "V/F", "V/E"}, {4, "V/E", ""}})), "MoveToEdge");
  EXPECT_EQ(SkillFor(T({{4, "V/F", "V/E"}, {4, "V/E", "V/F"}})), "MoveAroundEdge");
  EXPECT_EQ(SkillFor(T({{4, "V/F", "V/E"}, {4, "V/E", "E/E-2"}})), "DrawOverEdge");
  EXPECT_EQ(SkillFor(T({{4, "E/E-2", "V/E"}, {4, "V/E", ""}})), "PullOffEdge");
  EXPECT_EQ(SkillFor(T({{4, "E/E-2", "E/V"}, {4, "E/V", "E/E-2"}})), "SlideAlongEdge");
  EXPECT_EQ(SkillFor(T({{4, "", "V/E"}, {4, "V/E", "V/F"}})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({{4, "E/E-2", "E/E-1"}})), "ChangeContact");
}

}  // namespace
}  // namespace virep::teach
