// The simulated robot cell of the on-line phase: a position-controlled arm whose gripper holds
// the scene's DLO (the teaching session's physics and contact selection, the commanded tool
// pose as the device pose) and a wrist F/T sensor. The executor of the skill IR and the
// URScript interpreter (tests/tools) both drive it, one 1 ms robot cycle at a time.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/base/status.h"
#include "common/exec/executor.h"
#include "common/geometry/pose.h"
#include "common/teach/session.h"

namespace virep::exec {

using Vec6 = Eigen::Matrix<double, 6, 1>;

class SimCell {
 public:
  static constexpr double kTick = 1e-3;  ///< s: the robot's interpolation cycle and the simulation step.

  /// @returns InvalidArgument for max_time outside (0, 3600] s or an unusable scene / options.
  static Result<std::unique_ptr<SimCell>> Create(const world::Scene& scene, const ExecOptions& options);

  /// One robot cycle at the commanded tool pose X.
  void Tick(const geometry::Pose& X);
  /// Cycles at the current pose for `seconds`.
  void Hold(double seconds);
  /// The moving average of the sensor in the tool frame (F, M): payload-compensated, with bias
  /// and noise, less the reading at the last ZeroSensor.
  Vec6 Average() const { return Mean() - zero_; }
  /// Subtracts the current reading from those that follow (URScript zero_ftsensor): at rest in
  /// free space it removes the sensor's bias and what the payload compensation leaves of a
  /// cable that sags (both comparable to a soft cable's contact forces).
  void ZeroSensor() { zero_ = Mean(); }
  /// The selected contact state (judged from the geometry the sensor never sees).
  std::string State() const { return state_ ? state_->ToString() : "N"; }
  const geometry::Pose& pose() const { return X_; }
  double time() const { return t_; }
  long undone() const { return undone_; }
  bool over_time() const { return t_ > o_.max_time; }
  const ExecOptions& options() const { return o_; }

 private:
  SimCell(std::unique_ptr<teach::TeachingSession> session, const ExecOptions& options);
  Vec6 Read(const dlo::Wrench& device);
  Vec6 Mean() const { return filled_ ? Vec6(sum_ / static_cast<double>(filled_)) : Vec6::Zero(); }

  std::unique_ptr<teach::TeachingSession> session_;
  ExecOptions o_;
  std::mt19937_64 rng_;
  Vec6 bias_{Vec6::Zero()};
  std::vector<Vec6> window_;
  Vec6 sum_{Vec6::Zero()};
  Vec6 zero_{Vec6::Zero()};
  size_t next_{0}, filled_{0};
  geometry::Pose X_{geometry::Pose::Identity()};
  const contact::ContactState* state_{nullptr};
  Eigen::Vector3d com_T_{Eigen::Vector3d::Zero()};
  double mass_{0.0};
  double t_{0.0};
  long undone_{0};
};

}  // namespace virep::exec
