// Haptic devices behind one interface. `replay:FILE` plays a demonstration CSV in real time
// (the default for the demo and the tests; it renders no force). Force-capable drivers
// (OpenHaptics HD, Force Dimension SDK) and `spacemouse` (libspnav) implement the same
// interface when their SDKs are found; this build has replay only.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "common/base/status.h"
#include "common/geometry/pose.h"
#include "common/teach/demonstration.h"

namespace virep::client {

struct DeviceSample {
  geometry::Pose X_WD{geometry::Pose::Identity()};  ///< Device pose in the world frame.
  bool grip{true};
};

class Device {
 public:
  virtual ~Device() = default;
  /// The device's pose at t seconds since the start; false once a replay has ended.
  virtual bool Read(double t, DeviceSample* out) = 0;
  /// Commands a force (N, world frame); a device without actuators ignores it.
  virtual void Command(const Eigen::Vector3d& force) = 0;
  virtual std::string name() const = 0;
  /// The pose where the demonstration starts (replay: its first row).
  virtual DeviceSample Home() = 0;
};

/// "replay:FILE". @returns InvalidArgument for an unknown device or a bad file (naming it).
Result<std::unique_ptr<Device>> OpenDevice(const std::string& spec);

}  // namespace virep::client
