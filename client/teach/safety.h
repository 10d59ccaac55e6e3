// Client-side force safety, always on (dlo-and-haptics.md §5): a magnitude clamp, a slew limit,
// and a watchdog that holds the last force at most `hold` without an update, fades it to zero
// by `fade`, and re-arms with a ramp when updates come back. Pure logic: the caller gives the
// time; no DDS, no device.
#pragma once

#include <optional>

#include <Eigen/Core>

namespace virep::client {

struct SafetyLimits {
  double max_force{10.0};   ///< N, magnitude clamp of the commanded force.
  double max_slew{400.0};   ///< N/s, largest change of the commanded force per second.
  double hold{0.020};       ///< s without an update: the last force is held ...
  double fade{0.100};       ///< ... then faded linearly to zero by this age.
  double rearm{0.100};      ///< s of ramp from zero when updates resume after a trip.
};

enum class SafetyState { kOk, kHolding, kFading, kTripped, kRearming };
const char* SafetyStateName(SafetyState s);

class ForceSafety {
 public:
  explicit ForceSafety(SafetyLimits limits = {});
  /// One device tick at time t (s, increasing). `update` is a force received since the last
  /// tick, if any. Returns the force to command.
  Eigen::Vector3d Tick(double t, const std::optional<Eigen::Vector3d>& update);
  SafetyState state() const { return state_; }
  const SafetyLimits& limits() const { return limits_; }

 private:
  SafetyLimits limits_;
  SafetyState state_{SafetyState::kTripped};
  Eigen::Vector3d target_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d commanded_{Eigen::Vector3d::Zero()};
  double last_update_{-1e9};
  double rearm_start_{0.0};
  double last_t_{0.0};
  bool ever_updated_{false};
};

}  // namespace virep::client
