// Replays a demonstration through the DLO simulation only (no contact-state pipeline):
// `virep simulate` (architecture.md §4.4).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "common/base/status.h"
#include "common/dlo/dlo.h"
#include "common/teach/demonstration.h"
#include "common/world/scene.h"

namespace virep::teach {

/// One reported frame.
struct SimFrame {
  long index{0};
  double t{0.0};
  std::vector<Eigen::Vector3d> nodes;  ///< V0 to V1, world frame.
  geometry::Pose X_WG{geometry::Pose::Identity()};
  dlo::Wrench wrench;  ///< What the DLO exerts on the gripper (world, about the gripper point).
  int contacts{0};
  bool recovered{false};
  bool unsettled{false};  ///< The contact set did not settle on this frame (degraded).
};

/// Steps the scene's DLO through every sample and returns every `every`-th frame (0: only the
/// last sample). @returns InvalidArgument for an empty demonstration or bad times.
Result<std::vector<SimFrame>> Simulate(const world::Scene& scene, const Demonstration& demo, long every,
                                       const dlo::ElasticOptions& options = {});

}  // namespace virep::teach
