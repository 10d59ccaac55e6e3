#include "common/teach/plausibility.h"

#include <gtest/gtest.h>

#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "tests/utilities/paper_demo.h"

namespace virep::teach {
namespace {

const geometry::Aabb kBox{Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 1, 2)};

// 1 s at `dt` moving along x at `speed` (m/s) from the origin + 1 m up; lines 2.. (a header).
Demonstration Straight(double dt, double speed, int n = 1000) {
  Demonstration d;
  for (int i = 0; i < n; ++i) {
    d.samples.push_back(DemoSample{i * dt, geometry::MakePose({-0.9 + speed * i * dt, 0, 1}), true});
    d.lines.push_back(i + 2);
  }
  return d;
}

std::string Refusal(const Demonstration& d, const geometry::Aabb& box = kBox) {
  std::vector<std::string> warnings;
  const Status s = CheckPlausible(d, box, MotionLimits{}, &warnings);
  return s.ok() ? "" : s.message();
}

GTEST_TEST(PlausibilityTest, ThePaperDemonstrationIsAHandsAndGetsNoWarning) {
  const io::LoadedScene scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value();
  const Demonstration d = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  std::vector<std::string> warnings;
  EXPECT_TRUE(CheckPlausible(d, scene.scene.workspace(), MotionLimits{}, &warnings).ok());
  EXPECT_TRUE(warnings.empty());
}

// The reproduction: x = 1e308 in one row (finite) is refused, naming the line.
GTEST_TEST(PlausibilityTest, AHugeFiniteCoordinateIsRefusedWithItsLine) {
  Demonstration d = Straight(1e-3, 0.1);
  d.samples[98].X_WD.translation().x() = 1e308;
  const std::string m = Refusal(d);
  EXPECT_NE(m.find("sample 98 (line 100, t = 0.098 s)"), std::string::npos) << m;
  EXPECT_NE(m.find("outside the scene's workspace"), std::string::npos) << m;
}

// The rule at its boundary: the workspace is closed; 1 um beyond any face is refused.
GTEST_TEST(PlausibilityTest, TheWorkspaceBoundaryIsInsideAndOneMicronBeyondIsNot) {
  for (int axis = 0; axis < 3; ++axis) {
    for (const bool high : {false, true}) {
      Demonstration d = Straight(1e-3, 0.0, 2);  // Two samples on the face: no speed involved.
      Eigen::Vector3d p = d.samples[0].X_WD.translation();
      p[axis] = high ? kBox.hi[axis] : kBox.lo[axis];
      for (DemoSample& s : d.samples) s.X_WD.translation() = p;
      EXPECT_EQ(Refusal(d), "") << axis << high;
      d.samples[1].X_WD.translation()[axis] += high ? 1e-6 : -1e-6;
      EXPECT_NE(Refusal(d).find("sample 1 (line 3, t = 0.001 s): device position"), std::string::npos)
          << axis << high << Refusal(d);
    }
  }
}

// Speed: 4.9 m/s is a (fast) hand's, 5.1 m/s is not; a one-sample 10 m jump is refused.
GTEST_TEST(PlausibilityTest, SpeedsAboveTheLimitAreRefusedBelowAccepted) {
  const geometry::Aabb big{Eigen::Vector3d(-20, -20, -20), Eigen::Vector3d(20, 20, 20)};
  EXPECT_EQ(Refusal(Straight(1e-3, 4.9, 300), big), "");
  const std::string fast = Refusal(Straight(1e-3, 5.1, 300), big);
  EXPECT_NE(fast.find("sample 1 (line 3"), std::string::npos) << fast;
  EXPECT_NE(fast.find("5.1 m/s (limit 5 m/s), faster than a hand"), std::string::npos) << fast;
  Demonstration jump = Straight(1e-3, 0.1);
  jump.samples[500].X_WD.translation().y() += 10.0;
  const std::string m = Refusal(jump, big);
  EXPECT_NE(m.find("sample 500 (line 502"), std::string::npos) << m;
  EXPECT_NE(m.find("1e+04 m/s"), std::string::npos) << m;
}

GTEST_TEST(PlausibilityTest, TurningFasterThanAWristIsRefused) {
  for (const double rate : {29.0, 31.0}) {
    Demonstration d = Straight(1e-3, 0.0, 100);
    for (size_t i = 0; i < d.samples.size(); ++i) {
      d.samples[i].X_WD.linear() = Eigen::AngleAxisd(rate * d.samples[i].t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    }
    const std::string m = Refusal(d);
    EXPECT_EQ(m.empty(), rate < 30.0) << m;
    if (rate > 30) {
      EXPECT_NE(m.find("31 rad/s (limit 30 rad/s)"), std::string::npos) << m;
    }
  }
}

// Gaps longer than max_step are refused (the device was off); 50 ms itself is not a gap.
GTEST_TEST(PlausibilityTest, GapsAreRefusedAndStepsOffTheRateWarned) {
  for (const double gap : {10.0, 3600.0, 0.1, 0.051}) {
    Demonstration d = Straight(1e-3, 0.0, 10);
    for (size_t i = 5; i < d.samples.size(); ++i) d.samples[i].t += gap;
    const std::string m = Refusal(d);
    EXPECT_NE(m.find("sample 5 (line 7"), std::string::npos) << gap << m;
    EXPECT_NE(m.find("split the demonstration there"), std::string::npos) << m;
  }
  struct Case {
    double dt;
    long warned;
  };
  for (const Case c : {Case{1e-3, 0}, Case{4e-3, 0}, Case{2.5e-4, 0}, Case{5e-3, 99}, Case{1e-6, 99}, Case{0.05, 99}}) {
    std::vector<std::string> warnings;
    ASSERT_TRUE(CheckPlausible(Straight(c.dt, 0.0, 100), kBox, MotionLimits{}, &warnings).ok()) << c.dt;
    ASSERT_EQ(warnings.size(), c.warned > 0 ? 1u : 0u) << c.dt;
    if (c.warned > 0) {
      EXPECT_NE(warnings[0].find("99 of 99 time steps are outside 0.25-4 ms"), std::string::npos) << warnings[0];
      EXPECT_NE(warnings[0].find("first at sample 1 (line 3"), std::string::npos) << warnings[0];
    }
  }
}

GTEST_TEST(PlausibilityTest, TheGateJudgesAgainstThePoseUsedLast) {
  PoseGate gate(kBox, MotionLimits{});
  const geometry::Pose a = geometry::MakePose({0, 0, 1});
  const geometry::Pose far = geometry::MakePose({0.5, 0, 1});
  EXPECT_EQ(gate.Check(0.0, far), PoseVerdict::kOk);  // No reference yet: only the workspace.
  gate.Use(0.0, a);
  EXPECT_EQ(gate.Check(1e-3, far), PoseVerdict::kTooFast);
  gate.Use(1e-3, a);  // Held: the next pose is judged against the held one over 1 ms.
  EXPECT_EQ(gate.Check(2e-3, far), PoseVerdict::kTooFast);
  EXPECT_EQ(gate.Check(2e-3, geometry::MakePose({0.004, 0, 1})), PoseVerdict::kOk);
  geometry::Pose nan = a;
  nan.translation().z() = NAN;
  EXPECT_EQ(gate.Check(3e-3, nan), PoseVerdict::kNotFinite);
  EXPECT_EQ(gate.Check(3e-3, geometry::MakePose({0, 0, -0.1})), PoseVerdict::kOutsideWorkspace);
  MotionLimits bad;
  bad.max_speed = 0;
  EXPECT_FALSE(ValidateMotionLimits(bad).ok());
  bad = MotionLimits{};
  bad.max_nominal_step = 1.0;  // Above max_step.
  EXPECT_FALSE(ValidateMotionLimits(bad).ok());
}

}  // namespace
}  // namespace virep::teach
