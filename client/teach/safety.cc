#include "client/teach/safety.h"

#include <algorithm>
#include <cmath>

namespace virep::client {

const char* SafetyStateName(SafetyState s) {
  switch (s) {
    case SafetyState::kOk: return "ok";
    case SafetyState::kHolding: return "holding";
    case SafetyState::kFading: return "fading";
    case SafetyState::kTripped: return "tripped";
    case SafetyState::kRearming: return "rearming";
  }
  return "?";
}

namespace {
// An update older than this (s) is being held: three ticks at 1 kHz (one late packet is normal).
constexpr double kLateUpdate = 0.003;
// Ages are differences of clock readings: the tick at the fade age trips even when rounding
// makes the difference a few ulps short of it.
constexpr double kAgeRounding = 1e-9;  // s
}  // namespace

ForceSafety::ForceSafety(SafetyLimits limits) : limits_(limits) {}

Eigen::Vector3d ForceSafety::Tick(double t, const std::optional<Eigen::Vector3d>& update) {
  // Time never goes back: a clock stepping back is held at the last tick's time (it gave a
  // negative ramp scale, a reversed force, and with no ramp a NaN).
  t = std::max(t, last_t_);
  const double dt = t - last_t_;
  last_t_ = t;
  if (update && update->allFinite()) {
    if (state_ == SafetyState::kTripped) rearm_start_ = t;  // Updates resume: ramp back in.
    target_ = *update;
    last_update_ = t;
    ever_updated_ = true;
  }
  const double age = t - last_update_;
  double scale = 1.0;
  if (!ever_updated_ || age >= limits_.fade - kAgeRounding) {
    state_ = SafetyState::kTripped;
    scale = 0.0;
  } else if (age > limits_.hold) {
    state_ = SafetyState::kFading;
    scale = 1.0 - (age - limits_.hold) / (limits_.fade - limits_.hold);
  } else if (t - rearm_start_ < limits_.rearm) {
    state_ = SafetyState::kRearming;
    scale = (t - rearm_start_) / limits_.rearm;
  } else {
    state_ = age > kLateUpdate ? SafetyState::kHolding : SafetyState::kOk;
  }
  Eigen::Vector3d wanted = scale * target_;
  if (wanted.norm() > limits_.max_force) wanted *= limits_.max_force / wanted.norm();
  // Slew limit, except towards zero when tripped (cutting force is always safe).
  const Eigen::Vector3d step = wanted - commanded_;
  const double max_step = limits_.max_slew * dt;
  if (state_ == SafetyState::kTripped) {
    commanded_ = wanted;
  } else if (step.norm() > max_step) {
    commanded_ += step * (max_step / step.norm());
  } else {
    commanded_ = wanted;
  }
  return commanded_;
}

}  // namespace virep::client
