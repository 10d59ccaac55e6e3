// A recorded demonstration: device poses at the haptic rate.
#pragma once

#include <string>
#include <vector>

#include "common/geometry/pose.h"

namespace virep::teach {

/// One haptic sample: time (s), device pose mapped into the world frame, grip button.
struct DemoSample {
  double t{0.0};
  geometry::Pose X_WD{geometry::Pose::Identity()};
  bool grip{true};
};

struct Demonstration {
  std::string name;    ///< File name or archive id, for provenance.
  std::string sha256;  ///< Of the source bytes, when known.
  std::vector<DemoSample> samples;
  std::vector<long> lines;  ///< Source line of each sample (empty when not read from a file).
};

}  // namespace virep::teach
