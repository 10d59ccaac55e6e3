// A recorded demonstration: device poses at the haptic rate.
#pragma once

#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/geometry/pose.h"

namespace virep::teach {

/// One haptic sample: time (s), device pose mapped into the world frame, grip button.
struct DemoSample {
  double t{0.0};
  geometry::Pose X_WD{geometry::Pose::Identity()};
  bool grip{true};
};

/// A demonstration read one sample at a time (too long to hold), twice: a check pass and the
/// replay (io::DemoCsvReader).
class DemoStream {
 public:
  virtual ~DemoStream() = default;
  /// The next sample: true, false after the last, or an error naming where.
  virtual Result<bool> Next(DemoSample* sample) = 0;
  virtual long line() const = 0;  ///< Source line of the last sample, or -1.
  virtual Status Rewind() = 0;
  virtual const std::string& name() const = 0;
  virtual std::string sha256() const = 0;  ///< Of the source bytes, after the last sample.
};

struct Demonstration {
  std::string name;    ///< File name or archive id, for provenance.
  std::string sha256;  ///< Of the source bytes, when known.
  std::vector<DemoSample> samples;
  std::vector<long> lines;  ///< Source line of each sample (empty when not read from a file).
};

}  // namespace virep::teach
