// The passivity controller on a delayed stiff contact: a 1-DOF hand (0.2 kg, 1 N s/m of grip
// damping) pushes with 2 N into a 3000 N/m wall that the server computes from poses that reach
// it 25-30 ms late, its force coming back as late, 5 % of messages lost each way (50 ms delay,
// 10 ms jitter round trip). Without the controller the hand is thrown hundreds of millimetres
// off the wall, again and again, at the force clamp; with it the observer's energy never goes
// below zero, the hand stays within millimetres of the wall and the motion does not grow.
#include "client/teach/passivity.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "client/teach/link.h"
#include "client/teach/safety.h"

namespace virep::client {
namespace {

struct Outcome {
  double min_energy{0};
  double first_half_amplitude{0}, second_half_amplitude{0};  // of x over 0-2.5 s and 2.5-5 s
  double max_force{0};
  long active{0};
};

Outcome DelayedWall(bool passivity) {
  constexpr double T = 1e-3, m = 0.2, b = 1.0, push = 2.0, K = 3000.0;
  const LinkImpairment one_way{0.025, 0.005, 0.05};
  ImpairedLink up(one_way, 7), down(one_way, 11);
  ForceSafety safety;
  PassivityController pc;
  double x = -0.01, v = 0.0, x_server = x;
  Outcome o;
  double lo1 = 1e9, hi1 = -1e9, lo2 = 1e9, hi2 = -1e9;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * T;
    up.Send(t, Eigen::Vector3d(x, 0, 0));
    if (auto p = up.Receive(t)) x_server = p->x();
    down.Send(t, Eigen::Vector3d(-K * std::max(0.0, x_server), 0, 0));  // The server's wall.
    Eigen::Vector3d f = safety.Tick(t, down.Receive(t));
    if (passivity) f = pc.Apply(f, Eigen::Vector3d(v, 0, 0), T);
    o.min_energy = std::min(o.min_energy, pc.energy());
    o.max_force = std::max(o.max_force, std::abs(f.x()));
    v += T * (push + f.x() - b * v) / m;
    x += T * v;
    if (t < 2.5) lo1 = std::min(lo1, x), hi1 = std::max(hi1, x);
    if (t >= 2.5) lo2 = std::min(lo2, x), hi2 = std::max(hi2, x);
  }
  o.first_half_amplitude = hi1 - lo1;
  o.second_half_amplitude = hi2 - lo2;
  o.active = pc.active_periods();
  return o;
}

GTEST_TEST(PassivityTest, DelayedStiffContactStaysPassiveBoundedAndDoesNotGrow) {
  const Outcome without = DelayedWall(false), with = DelayedWall(true);
  // The case is a real one: without the controller the contact is violently unstable.
  EXPECT_GT(without.second_half_amplitude, 0.3);  // m
  EXPECT_GE(without.max_force, SafetyLimits{}.max_force - 1e-9);
  // With it: passive (the observer never below zero), bounded, and not growing.
  EXPECT_GE(with.min_energy, -1e-12);
  EXPECT_LE(with.max_force, SafetyLimits{}.max_force + 1e-9);
  EXPECT_GT(with.active, 0);
  EXPECT_LT(with.second_half_amplitude, 0.03);  // m
  EXPECT_LE(with.second_half_amplitude, 1.5 * with.first_half_amplitude);
  EXPECT_LT(with.second_half_amplitude, 0.05 * without.second_half_amplitude);
}

GTEST_TEST(PassivityTest, APassiveForceIsLeftAlone) {
  PassivityController pc;
  // A spring pushed in and released: energy goes in and comes back, never more than went in.
  double x = 0, v = 0.1;
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d f(-500.0 * x, 0, 0);
    EXPECT_EQ(pc.Apply(f, Eigen::Vector3d(v, 0, 0), 1e-3), f) << k;
    v += 1e-3 * f.x() / 0.2;
    x += 1e-3 * v;
  }
  EXPECT_EQ(pc.active_periods(), 0);
}

GTEST_TEST(PassivityTest, AnActiveForceGetsExactlyTheDampingThatCancelsIt) {
  PassivityController pc;
  // A force along the motion would hand energy to the user: damped to zero net energy.
  const Eigen::Vector3d out = pc.Apply(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.5, 0, 0), 1e-3);
  EXPECT_NEAR(pc.energy(), 0.0, 1e-15);
  EXPECT_NEAR(out.x(), 0.0, 1e-12);  // alpha = 1 * 0.5e-3 / (1e-3 * 0.25) = 2: 1 - 2 * 0.5
  EXPECT_NEAR(pc.max_damping(), 2.0, 1e-12);
}

GTEST_TEST(LinkTest, DelaysJittersDropsAndDeliversTheNewest) {
  ImpairedLink link({0.050, 0.010, 0.0});
  link.Send(0.000, Eigen::Vector3d(1, 0, 0));
  link.Send(0.001, Eigen::Vector3d(2, 0, 0));
  EXPECT_FALSE(link.Receive(0.049).has_value());
  const auto late = link.Receive(0.070);
  ASSERT_TRUE(late.has_value());
  EXPECT_EQ(late->x(), 2.0);  // Both released by then: the newest wins.
  ImpairedLink lossy({0.0, 0.0, 0.05}, 3);
  int received = 0;
  for (int k = 0; k < 10000; ++k) {
    lossy.Send(k * 1e-3, Eigen::Vector3d(k, 0, 0));
    received += lossy.Receive(k * 1e-3).has_value();
  }
  EXPECT_NEAR(received, 9500, 150);
}

}  // namespace
}  // namespace virep::client
