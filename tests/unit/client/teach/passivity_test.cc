// The passivity controller on a delayed stiff contact: a 1-DOF hand (0.2 kg, 1 N s/m of grip
// damping) pushes with 2 N into a 3000 N/m wall that the server computes from poses that reach
// it 25-30 ms late, its force coming back as late, 5 % of messages lost each way (50 ms delay,
// 10 ms jitter round trip). Without the controller the hand is thrown hundreds of millimetres
// off the wall, again and again, at the force clamp; with it the observer's energy never goes
// below zero, the hand stays within millimetres of the wall and the motion does not grow; with
// the station's local model the wall is felt undelayed.
#include "client/teach/passivity.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "client/teach/link.h"
#include "client/teach/local_model.h"
#include "client/teach/safety.h"

namespace virep::client {
namespace {

struct Outcome {
  double min_energy{0};
  double first_half_amplitude{0}, second_half_amplitude{0};  // of x over 0-2.5 s and 2.5-5 s
  double max_force{0};
  long active{0};
  double rest{0};  // where the hand is at the end
};

enum class Station { kRaw, kPassivity, kLocalModel };

// The server's wall reaches the station with its context (LocalForceModel's inputs).
struct WallUpdate {
  Eigen::Vector3d w0, x0;
  double stiffness;
};

// kRaw renders the delayed force; kPassivity adds the controller; kLocalModel also renders on
// the local model between updates (the station's default).
Outcome DelayedWall(Station station) {
  constexpr double T = 1e-3, m = 0.2, b = 1.0, push = 2.0, K = 3000.0;
  const LinkImpairment one_way{0.025, 0.005, 0.05};
  ImpairedLink up(one_way, 7);
  ImpairedLinkOf<WallUpdate> down(one_way, 11);
  ForceSafety safety;
  PassivityController pc;
  LocalForceModel local;
  double x = -0.01, v = 0.0, x_server = x;
  Outcome o;
  double lo1 = 1e9, hi1 = -1e9, lo2 = 1e9, hi2 = -1e9;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * T;
    up.Send(t, Eigen::Vector3d(x, 0, 0));
    if (auto p = up.Receive(t)) x_server = p->x();
    down.Send(t, {Eigen::Vector3d(-K * std::max(0.0, x_server), 0, 0), Eigen::Vector3d(x_server, 0, 0),
                  x_server > 0 ? K : 0.0});  // The server's wall.
    std::optional<Eigen::Vector3d> w0;
    if (auto u = down.Receive(t)) {
      local.Update(u->w0, u->x0, u->stiffness);
      w0 = u->w0;
    }
    Eigen::Vector3d f = safety.Tick(t, w0);
    if (station == Station::kLocalModel) f = WithLocalCorrection(f, local, Eigen::Vector3d(x, 0, 0), safety.limits().max_force);
    if (station != Station::kRaw) f = pc.Apply(f, Eigen::Vector3d(v, 0, 0), T);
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
  o.rest = x;
  return o;
}

GTEST_TEST(PassivityTest, DelayedStiffContactStaysPassiveBoundedAndDoesNotGrow) {
  const Outcome without = DelayedWall(Station::kRaw), with = DelayedWall(Station::kPassivity);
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

// The same delayed wall rendered on the station from the server's force, the position of the
// pose it used and its stiffness (LocalForceModel): the wall the hand feels is the undelayed one,
// so it rests where its push meets the wall (push / K = 0.67 mm in), passive, and the
// passivity controller has next to nothing to do.
GTEST_TEST(LocalForceModelTest, ADelayedWallRenderedLocallyIsTheUndelayedWall) {
  const Outcome passivity_only = DelayedWall(Station::kPassivity), local = DelayedWall(Station::kLocalModel);
  std::printf("50 ms round trip, 3000 N/m wall: local model rests at %.3f mm (push / K = 0.667), second-half "
              "amplitude %.4f mm (passivity alone: %.3f mm), passivity active in %ld periods (alone: %ld)\n",
              1e3 * local.rest, 1e3 * local.second_half_amplitude, 1e3 * passivity_only.second_half_amplitude,
              local.active, passivity_only.active);
  EXPECT_NEAR(local.rest, 2.0 / 3000.0, 0.05e-3);
  EXPECT_LT(local.second_half_amplitude, 0.05e-3);
  EXPECT_LT(local.second_half_amplitude, 0.1 * passivity_only.second_half_amplitude);
  EXPECT_GE(local.min_energy, -1e-12);
  EXPECT_LE(local.max_force, SafetyLimits{}.max_force + 1e-9);
}

// The rule: pressed further along the force, the force grows by K per metre; along the
// surface it does not change; let go by more than w0 / K, it is zero, never a pull; an absurd
// stiffness is refused (0, counted); a watchdog-faded server force fades the correction.
GTEST_TEST(LocalForceModelTest, RendersTheServersForcePlusTheStiffnessAlongItNeverPulling) {
  LocalForceModel m;
  m.Update(Eigen::Vector3d(0, 0, 2.0), Eigen::Vector3d(0, 0, 0.1), 1000.0);  // Pushes up, at z = 0.1.
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0, 0, 0.099)).isApprox(Eigen::Vector3d(0, 0, 3.0)));  // 1 mm further in
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0.05, -0.02, 0.1)).isApprox(Eigen::Vector3d(0, 0, 2.0)));
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0, 0, 0.1015)).isApprox(Eigen::Vector3d(0, 0, 0.5)));
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0, 0, 0.2)).isZero());
  const Eigen::Vector3d deep(0, 0, 0.098);
  EXPECT_TRUE(WithLocalCorrection(Eigen::Vector3d(0, 0, 2.0), m, deep, 10.0).isApprox(Eigen::Vector3d(0, 0, 4.0)));
  EXPECT_TRUE(WithLocalCorrection(Eigen::Vector3d(0, 0, 1.0), m, deep, 10.0).isApprox(Eigen::Vector3d(0, 0, 2.0)));
  EXPECT_TRUE(WithLocalCorrection(Eigen::Vector3d::Zero(), m, deep, 10.0).isZero());
  EXPECT_NEAR(WithLocalCorrection(Eigen::Vector3d(0, 0, 2.0), m, Eigen::Vector3d(0, 0, 0.0), 10.0).norm(), 10.0, 1e-12);
  m.Update(Eigen::Vector3d(0, 0, 2.0), Eigen::Vector3d(0, 0, 0.1), std::nan(""));
  EXPECT_EQ(m.refused_stiffness(), 1);
  EXPECT_TRUE(m.Render(deep).isApprox(Eigen::Vector3d(0, 0, 2.0)));
  m.Update(Eigen::Vector3d(0, 0, 2.0), Eigen::Vector3d(0, 0, 0.1), -5.0);
  EXPECT_EQ(m.refused_stiffness(), 2);
}

// With the server's axis (where the contacts push), the stiffness acts along it and not along
// the force: a force leaning by friction does not stiffen the sliding direction; a cable's
// weight pulling against the push gets no extra pull when the hand lifts (only less push, down
// to none); pressed in, the push grows by K per metre; an axis that is not a unit vector is
// refused (counted) and the force's direction used.
GTEST_TEST(LocalForceModelTest, RendersTheStiffnessAlongTheServersAxis) {
  LocalForceModel m;
  const Eigen::Vector3d up(0, 0, 1), x0(0, 0, 0.1);
  m.Update(Eigen::Vector3d(0.8, 0, 2.0), x0, 1000.0, up);  // friction leans the force along +x
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0.01, 0, 0.1)).isApprox(Eigen::Vector3d(0.8, 0, 2.0)));  // slid 1 cm
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0, 0, 0.099)).isApprox(Eigen::Vector3d(0.8, 0, 3.0)));   // 1 mm in
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0, 0, 0.2)).isApprox(Eigen::Vector3d(0.8, 0, 0.0)));     // let go
  // The hanging cable's tip on the table: the weight pulls down, the table pushes up.
  m.Update(Eigen::Vector3d(0, 0, -0.3), x0, 1000.0, up);
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0, 0, 0.101)).isApprox(Eigen::Vector3d(0, 0, -0.3)));  // lifted: no pull added
  EXPECT_TRUE(m.Render(Eigen::Vector3d(0, 0, 0.0995)).isApprox(Eigen::Vector3d(0, 0, 0.2)));  // pressed: more push
  EXPECT_EQ(m.refused_axis(), 0);
  for (const Eigen::Vector3d& bad : {Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(NAN, 0, 1), Eigen::Vector3d(0, 0.1, 0.9)}) {
    m.Update(Eigen::Vector3d(0.8, 0, 2.0), x0, 1000.0, bad);
    // Along the force's direction, as without an axis.
    const Eigen::Vector3d n = Eigen::Vector3d(0.8, 0, 2.0).normalized();
    EXPECT_TRUE(m.Render(x0 - 1e-3 * n).isApprox(Eigen::Vector3d(0.8, 0, 2.0) + n));
  }
  EXPECT_EQ(m.refused_axis(), 3);
  EXPECT_EQ(m.refused_stiffness(), 0);
}

// What the model takes from the wire: a stiffness of 0 (free space) is valid, one that is
// negative or not finite is refused and counted; no axis (zero) is valid, a bad one counted; a
// force or anchor that is not finite renders nothing; a device position that is not finite renders the
// server's force unchanged (never a NaN to the motors).
GTEST_TEST(LocalForceModelTest, TakesWhatIsValidCountsWhatIsNotAndNeverRendersNaN) {
  LocalForceModel m;
  const Eigen::Vector3d w0(0, 0, 2.0), x0(0, 0, 0.1), deep(0, 0, 0.099);
  m.Update(w0, x0, 0.0);
  m.Update(w0, x0, 1000.0, Eigen::Vector3d::Zero());
  EXPECT_EQ(m.refused_stiffness(), 0);
  EXPECT_EQ(m.refused_axis(), 0);
  EXPECT_TRUE(m.Render(deep).isApprox(Eigen::Vector3d(0, 0, 3.0)));
  m.Update(w0, x0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.refused_stiffness(), 1);
  EXPECT_TRUE(m.Render(deep).isApprox(w0));
  m.Update(Eigen::Vector3d(NAN, 0, 2.0), x0, 1000.0, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(m.Render(deep).isZero());
  EXPECT_TRUE(m.w0().isZero());
  m.Update(w0, Eigen::Vector3d(0, 0, NAN), 1000.0, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(m.Render(deep).isZero());
  m.Update(w0, x0, 1000.0, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d f = m.Render(Eigen::Vector3d(0, NAN, 0.099));
  EXPECT_TRUE(f.allFinite());
  EXPECT_TRUE(f.isApprox(w0));
  EXPECT_TRUE(WithLocalCorrection(w0, m, Eigen::Vector3d(NAN, 0, 0), 10.0).isApprox(w0));
}

// The anchor of the local model: the position sent with the echoed seq, as long as it is
// kept; an echo older than the ring, or of a seq never sent, anchors where the device is now.
GTEST_TEST(LocalForceModelTest, TheEchoedSeqFindsThePositionOfThePoseTheServerUsed) {
  SentPoses sent(100);
  for (std::uint64_t seq = 1; seq <= 250; ++seq) sent.Record(seq, Eigen::Vector3d(1e-3 * static_cast<double>(seq), 0, 0));
  const Eigen::Vector3d now(9, 9, 9);
  EXPECT_EQ(sent.At(250, now), Eigen::Vector3d(0.25, 0, 0));
  EXPECT_EQ(sent.At(151, now), Eigen::Vector3d(0.151, 0, 0));
  EXPECT_EQ(sent.At(150, now), now);  // overwritten by 250
  EXPECT_EQ(sent.At(251, now), now);  // not sent yet
  EXPECT_EQ(sent.At(0, now), now);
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
