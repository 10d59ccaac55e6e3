// The SpaceMouse driver: the puck-to-world mapping, and the real libspnav client against a
// spacenavd stand-in on a UNIX socket ($SPNAV_SOCKET) that speaks the daemon's protocol
// (protocol request answered with v0, then 8 x int32 events).
#include "client/teach/spacemouse.h"

#include <array>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tests/utilities/fake_spacenavd.h"

namespace virep::client {
namespace {

GTEST_TEST(SpaceMouseTest, PuckAxesMapToTheWorldByAProperRotationAtTheLimitsSpeeds) {
  const VirtualDevice::Limits limits;
  const auto v = [&](int i) {
    std::array<int, 6> a{};
    a[static_cast<size_t>(i)] = static_cast<int>(kSpaceMouseFullScale);
    return TwistFromSpaceMouse(a, limits);
  };
  EXPECT_TRUE(v(0).v.isApprox(Eigen::Vector3d(limits.max_speed, 0, 0)));   // right
  EXPECT_TRUE(v(1).v.isApprox(Eigen::Vector3d(0, 0, limits.max_speed)));   // up
  EXPECT_TRUE(v(2).v.isApprox(Eigen::Vector3d(0, -limits.max_speed, 0)));  // towards the operator
  // Right-handed: x cross y = z, for translations and for the rotation axes alike.
  EXPECT_TRUE(v(0).v.cross(v(1).v).normalized().isApprox(v(2).v.normalized()));
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(v(3 + i).w.normalized().isApprox(v(i).v.normalized())) << i;
    EXPECT_NEAR(v(3 + i).w.norm(), limits.max_rate, 1e-12);
  }
  EXPECT_TRUE(v(3).v.isZero() && v(0).w.isZero());
}

#ifdef VIREP_HAVE_SPNAV
// Reads the device for `seconds` of wall time (as the station's 1 kHz loop does).
DeviceSample ReadFor(Device* d, double seconds, bool* alive = nullptr) {
  DeviceSample s;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  bool ok = true;
  while (std::chrono::steady_clock::now() < until) {
    ok = d->Read(0.0, &s) && ok;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (alive) *alive = ok;
  return s;
}

GTEST_TEST(SpaceMouseTest, ThePuckMovesTheDeviceThroughSpacenavdAndItsButtonTogglesTheGrip) {
  testing::FakeSpacenavd daemon;
  ASSERT_EQ(setenv("SPNAV_SOCKET", daemon.path().c_str(), 1), 0);
  const Eigen::Vector3d lo(-1, -1, -1), hi(1, 1, 1);
  auto opened = OpenSpaceMouse(geometry::Pose::Identity(), lo, hi);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  ASSERT_TRUE(daemon.Connected());
  Device& d = **opened;
  EXPECT_FALSE(OpenSpaceMouse(geometry::Pose::Identity(), lo, hi).ok());  // libspnav: one per process
  EXPECT_TRUE(ReadFor(&d, 0.1).X_WD.translation().isZero());            // at rest: home

  // Half way right: 0.04 m/s. spacenavd sends events on change only, so a held deflection
  // moves the device past the 0.25 s a command lasts.
  daemon.Motion(175, 0, 0, 0, 0, 0);
  const Eigen::Vector3d p = ReadFor(&d, 0.5).X_WD.translation();
  std::printf("half deflection for 0.5 s: moved %.1f mm along x (20 expected)\n", 1e3 * p.x());
  EXPECT_GT(p.x(), 0.015);
  EXPECT_LT(p.x(), 0.024);
  EXPECT_NEAR(p.y(), 0.0, 1e-9);
  EXPECT_NEAR(p.z(), 0.0, 1e-9);
  daemon.Motion(0, 0, 0, 0, 0, 0);  // released: it stops where it is
  const Eigen::Vector3d q = ReadFor(&d, 0.05).X_WD.translation();
  EXPECT_LT((ReadFor(&d, 0.2).X_WD.translation() - q).norm(), 1e-9);
  // A turn about the puck's vertical axis turns the gripper about the world's z.
  daemon.Motion(0, 0, 0, 0, 350, 0);
  const Eigen::AngleAxisd turned(ReadFor(&d, 0.3).X_WD.rotation());
  EXPECT_GT(turned.angle(), 0.2);
  EXPECT_GT(turned.axis().z(), 0.999);
  daemon.Motion(0, 0, 0, 0, 0, 0);

  EXPECT_TRUE(ReadFor(&d, 0.02).grip);
  daemon.Press(0);
  EXPECT_FALSE(ReadFor(&d, 0.02).grip);
  daemon.Press(0);
  EXPECT_TRUE(ReadFor(&d, 0.02).grip);

  // The daemon goes away: the device holds still and says it has ended.
  daemon.Motion(350, 0, 0, 0, 0, 0);
  daemon.Hangup();
  bool alive = true;
  const Eigen::Vector3d r = ReadFor(&d, 0.05, &alive).X_WD.translation();
  EXPECT_FALSE(alive);
  EXPECT_LT((ReadFor(&d, 0.2).X_WD.translation() - r).norm(), 1e-9);
}

GTEST_TEST(SpaceMouseTest, WithoutSpacenavdOpeningSaysSo) {
  if (std::filesystem::exists("/var/run/spnav.sock") || std::filesystem::exists("/etc/spnavrc")) {
    GTEST_SKIP() << "this machine runs spacenavd";
  }
  ASSERT_EQ(setenv("SPNAV_SOCKET", "/nonexistent/spnav.sock", 1), 0);
  auto opened = OpenSpaceMouse(geometry::Pose::Identity(), -Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones());
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(opened.status().message().find("spacenavd"), std::string::npos) << opened.status().message();
}
#endif

}  // namespace
}  // namespace virep::client
