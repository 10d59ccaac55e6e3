// History in contact-state selection: gap hysteresis (delta_on / delta_off) and label
// hysteresis (mu), so tremor at a boundary does not flip the state every sample.
#include "common/contact/selection.h"

#include <gtest/gtest.h>

#include "tests/utilities/scenes.h"

namespace virep::contact {
namespace {

using Eigen::Vector3d;

constexpr double kR = 0.002, kL = 0.06;

std::vector<Vector3d> Tilted(double deg, double gap = 0.0) {
  const Vector3d tip(0, 0, 0.05 + kR + gap);
  const double a = deg * M_PI / 180.0;
  return {tip, tip + kL * Vector3d(std::cos(a), 0, std::sin(a))};
}

class SelectionTest : public ::testing::Test {
 protected:
  world::Scene scene_ = testing::MakeScene({testing::Box(7, {0.1, 0.1, 0.1}, Vector3d::Zero())}, kL, kR);
  dlo::DloModel model_ = dlo::DloModel::FromSpec(scene_.dlo()).value();
};

TEST_F(SelectionTest, GapHysteresis) {
  ContactSelector selector(scene_, model_, ContactParams{});
  EXPECT_EQ(selector.Update(Tilted(0, 0.0008)).ToString(), "N");      // > delta_on: no new contact
  EXPECT_EQ(selector.Update(Tilted(0, 0.0004)).ToString(), "E/F,7");  // < delta_on: contact
  EXPECT_EQ(selector.Update(Tilted(0, 0.0008)).ToString(), "E/F,7");  // < delta_off: kept
  EXPECT_EQ(selector.Update(Tilted(0, 0.0011)).ToString(), "N");      // > delta_off: released
  EXPECT_EQ(selector.Update(Tilted(0, 0.0008)).ToString(), "N");
}

TEST_F(SelectionTest, LabelHysteresisAroundThetaN) {
  ContactSelector selector(scene_, model_, ContactParams{});
  EXPECT_EQ(selector.Update(Tilted(12)).ToString(), "V/F,7");
  EXPECT_EQ(selector.Update(Tilted(9)).ToString(), "V/F,7");  // within mu of 10 degrees: kept
  EXPECT_EQ(selector.Update(Tilted(7)).ToString(), "E/F,7");  // beyond mu: switches
  EXPECT_EQ(selector.Update(Tilted(11)).ToString(), "E/F,7");  // back within mu: kept
  EXPECT_EQ(selector.Update(Tilted(13)).ToString(), "V/F,7");
  // A fresh selector decides at theta_n itself.
  ContactSelector fresh(scene_, model_, ContactParams{});
  EXPECT_EQ(fresh.Update(Tilted(9)).ToString(), "E/F,7");
  selector.Reset();
  EXPECT_EQ(selector.Update(Tilted(11)).ToString(), "V/F,7");
}

TEST_F(SelectionTest, RejectsWrongNodeCountAndNaN) {
  ContactSelector selector(scene_, model_, ContactParams{});
  EXPECT_THROW(selector.Update({Vector3d::Zero()}), std::exception);
  EXPECT_THROW(selector.Update({Vector3d(NAN, 0, 0), Vector3d::Zero()}), std::exception);
}

}  // namespace
}  // namespace virep::contact
