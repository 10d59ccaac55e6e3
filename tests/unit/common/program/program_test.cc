#include "common/program/program.h"

#include <gtest/gtest.h>

namespace virep::program {
namespace {

Program OneStep() {
  Program p;
  Step s;
  s.skill = "EstablishContact";
  s.has_direction = true;
  s.direction_W = {0, 0, -1};
  p.steps.push_back(s);
  return p;
}

GTEST_TEST(ValidateProgramTest, AcceptsValidAndNamesTheBadField) {
  EXPECT_TRUE(ValidateProgram(OneStep()).ok());
  Program p = OneStep();
  p.steps[0].skill = "Teleport";
  EXPECT_NE(ValidateProgram(p).message().find("steps[0].skill"), std::string::npos);
  p = OneStep();
  p.steps[0].direction_W = {0, 0, -2};
  EXPECT_NE(ValidateProgram(p).message().find("direction"), std::string::npos);
  p = OneStep();
  p.steps[0].speed = 0;
  EXPECT_FALSE(ValidateProgram(p).ok());
  p = OneStep();
  p.steps[0].goal.translation().x() = NAN;
  EXPECT_FALSE(ValidateProgram(p).ok());
  p = OneStep();
  p.steps[0].index = 3;
  EXPECT_FALSE(ValidateProgram(p).ok());
}

}  // namespace
}  // namespace virep::program
