// What a view of a demonstration needs (issue 13): the scene's frames at about the rate a screen
// shows them (DLO polyline, gripper, device, contacts, force, state), the force felt at every
// few milliseconds, and the analysis (runs, transitions, program). Built by replaying the
// demonstration through the same teaching session as `virep analyze` (one pass).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/base/status.h"
#include "common/contact/contact.h"
#include "common/teach/demonstration.h"
#include "common/teach/pipeline.h"
#include "common/world/scene.h"

namespace virep::teach {

struct ViewContact {
  Eigen::Vector3d p_W{Eigen::Vector3d::Zero()};  ///< Contact point on the object.
  Eigen::Vector3d n_W{Eigen::Vector3d::UnitZ()};  ///< Normal, object -> DLO.
  contact::ContactClass cls{contact::ContactClass::kEF};
  int object_id{0};
};

/// One rendered frame (the content of the live SceneFrame topic).
struct ViewFrame {
  long index{0};  ///< Demonstration sample.
  double t{0.0};
  std::vector<Eigen::Vector3d> nodes;  ///< DLO polyline, world frame.
  geometry::Pose X_WG{geometry::Pose::Identity()};  ///< Simulated gripper.
  geometry::Pose X_WD{geometry::Pose::Identity()};  ///< Device pose used (the ghost).
  Eigen::Vector3d force{Eigen::Vector3d::Zero()};   ///< Rendered on the device (N, world).
  std::vector<ViewContact> contacts;
  std::string state;  ///< Selected composite state.
};

struct ReviewOptions {
  double frame_period{1.0 / 60.0};  ///< s between frames (a screen's rate).
  double force_period{5e-3};        ///< s between samples of the force plot.
  /// Frames at most: a longer demonstration gets a longer frame period (stated in the review).
  long max_frames{20000};
};

struct Review {
  double frame_period{0.0};  ///< s, as used.
  std::vector<ViewFrame> frames;
  std::vector<double> force_t, force_norm;  ///< s, N: |force on the device|.
  AnalysisResult analysis;
};

/// Replays `demo` (as teach::Analyze, same result in `analysis`) and keeps the view frames: the
/// first sample, then one per frame period, and the last. @returns Analyze's errors, and
/// InvalidArgument for non-positive or non-finite periods.
Result<Review> BuildReview(const world::Scene& scene, const std::string& scene_sha256, const Demonstration& demo,
                           const PipelineParams& params, const ReviewOptions& options = {});

}  // namespace virep::teach
