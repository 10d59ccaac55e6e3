// The station's force safety chain, tick by tick at 1 kHz.
#include "client/teach/safety.h"

#include <gtest/gtest.h>

namespace virep::client {
namespace {

constexpr double kDt = 1e-3;

// Steady updates of 5 N along x for `ms` ticks from t; returns the last commanded force.
Eigen::Vector3d Feed(ForceSafety* s, double* t, int ms, const Eigen::Vector3d& f = {5, 0, 0}) {
  Eigen::Vector3d out;
  for (int i = 0; i < ms; ++i) out = s->Tick(*t += kDt, f);
  return out;
}

GTEST_TEST(ForceSafetyTest, NoForceBeforeTheFirstUpdateThenARampIn) {
  ForceSafety s;
  double t = 0;
  EXPECT_EQ(s.Tick(t += kDt, std::nullopt), Eigen::Vector3d::Zero());
  EXPECT_EQ(s.state(), SafetyState::kTripped);
  const Eigen::Vector3d early = Feed(&s, &t, 20);
  EXPECT_EQ(s.state(), SafetyState::kRearming);
  EXPECT_LT(early.x(), 5.0 * 0.25);  // 20 ms into the 100 ms ramp.
  EXPECT_NEAR(Feed(&s, &t, 150).x(), 5.0, 1e-9);
  EXPECT_EQ(s.state(), SafetyState::kOk);
}

GTEST_TEST(ForceSafetyTest, HoldsAtMost20msFadesToZeroBy100msAndRearms) {
  ForceSafety s;
  double t = 0;
  Feed(&s, &t, 300);
  const double last_update = t;
  Eigen::Vector3d f;
  while (t < last_update + 0.020 - 1e-9) f = s.Tick(t += kDt, std::nullopt);
  EXPECT_NEAR(f.x(), 5.0, 1e-9);  // Held ...
  f = s.Tick(t += kDt, std::nullopt);
  EXPECT_EQ(s.state(), SafetyState::kFading);
  EXPECT_LT(f.x(), 5.0);  // ... fading from just after 20 ms ...
  while (t < last_update + 0.100 - 1e-9) f = s.Tick(t += kDt, std::nullopt);
  EXPECT_EQ(f, Eigen::Vector3d::Zero());  // ... and zero by 100 ms.
  EXPECT_EQ(s.state(), SafetyState::kTripped);
  f = s.Tick(t += kDt, Eigen::Vector3d(5, 0, 0));  // Updates resume: a ramp, not a jump.
  EXPECT_EQ(s.state(), SafetyState::kRearming);
  EXPECT_LT(f.x(), 0.1);
}

// The cut is never slew-limited: with a slew limit slower than the fade (20 N/s against 10 N
// over 80 ms) the force still lags the fade, and is zero at 100 ms all the same.
GTEST_TEST(ForceSafetyTest, ZeroBy100msWhateverTheSlewLimit) {
  SafetyLimits limits;
  limits.max_slew = 20.0;
  limits.rearm = 0.0;
  ForceSafety s(limits);
  double t = 0;
  EXPECT_NEAR(Feed(&s, &t, 1000, {10, 0, 0}).x(), 10.0, 1e-9);
  const double last_update = t;
  Eigen::Vector3d f;
  while (t < last_update + 0.100 - 1e-9) {
    f = s.Tick(t += kDt, std::nullopt);
    if (s.state() == SafetyState::kFading) {
      EXPECT_GT(f.x(), 5.0);  // the slew limit holds it back ...
    }
  }
  EXPECT_EQ(s.state(), SafetyState::kTripped);
  EXPECT_EQ(f, Eigen::Vector3d::Zero());  // ... not the cut.
}

// Late updates are reported (holding) with the force unchanged; a clock that steps back gives
// no slew budget.
GTEST_TEST(ForceSafetyTest, ReportsHoldingAndTakesNoSlewFromAClockSteppingBack) {
  SafetyLimits limits;
  limits.rearm = 0.0;
  ForceSafety s(limits);
  double t = 0;
  Feed(&s, &t, 100, {1, 0, 0});
  EXPECT_EQ(s.state(), SafetyState::kOk);
  for (int i = 0; i < 5; ++i) s.Tick(t += kDt, std::nullopt);
  EXPECT_EQ(s.state(), SafetyState::kHolding);
  EXPECT_NEAR(s.Tick(t += kDt, std::nullopt).x(), 1.0, 1e-12);
  const Eigen::Vector3d before = Feed(&s, &t, 1, {1, 0, 0});
  const Eigen::Vector3d back = s.Tick(t - 0.5, Eigen::Vector3d(9, 0, 0));  // 0.5 s earlier
  EXPECT_NEAR((back - before).norm(), 0.0, 1e-12);
}

GTEST_TEST(ForceSafetyTest, ClampsTheMagnitudeAndTheSlew) {
  SafetyLimits limits;
  limits.rearm = 0.0;
  ForceSafety s(limits);
  double t = 0;
  Feed(&s, &t, 200, {1, 0, 0});
  const Eigen::Vector3d step = s.Tick(t += kDt, Eigen::Vector3d(0, 100, 0));
  EXPECT_LE((step - Eigen::Vector3d(1, 0, 0)).norm(), limits.max_slew * kDt + 1e-9);  // 0.4 N per ms.
  const Eigen::Vector3d settled = Feed(&s, &t, 200, {0, 100, 0});
  EXPECT_NEAR(settled.norm(), limits.max_force, 1e-9);
  EXPECT_NEAR(settled.y(), limits.max_force, 1e-9);
  // A non-finite update is ignored (the last good force stays).
  EXPECT_NEAR(s.Tick(t += kDt, Eigen::Vector3d(NAN, 0, 0)).y(), limits.max_force, 1e-9);
}

}  // namespace
}  // namespace virep::client
