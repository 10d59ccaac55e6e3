// DLO model/state split and the Step() that advances the DLO with the gripper.
//
// The model is built once from the scene's DloSpec and is then read-only; everything that
// changes lives in DloState (MuJoCo's model/data split). Step() is the one entry point that the
// teaching pipeline, replay and the haptic loop call; the elastic rod plugs in behind it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "common/base/check.h"
#include "common/base/status.h"
#include "common/geometry/pose.h"
#include "common/world/scene.h"

namespace virep::dlo {

enum class DloKind { kRigid, kElastic };

/// Immutable DLO parameters. Thread safety: immutable; safe to share.
class DloModel {
 public:
  VIREP_DEFAULT_COPY_AND_MOVE_AND_ASSIGN(DloModel)

  /// @returns InvalidArgument if the spec is not supported by this build (elastic rods are
  ///          not yet simulated: their model is rejected rather than approximated).
  static Result<DloModel> FromSpec(const world::DloSpec& spec);

  DloKind kind() const { return kind_; }
  double length() const { return length_; }
  double radius() const { return radius_; }
  double grasp() const { return grasp_; }
  int num_segments() const { return num_segments_; }
  int num_nodes() const { return num_segments_ + 1; }
  double segment_length() const { return length_ / num_segments_; }
  /// Arc length of node i (m).
  double NodeArcLength(int i) const { return segment_length() * i; }
  /// Mass of the DLO (kg).
  double mass() const { return mass_; }

 private:
  DloModel() = default;
  DloKind kind_{DloKind::kRigid};
  double length_{0.2};
  double radius_{0.004};
  double grasp_{0.2};
  int num_segments_{1};
  double mass_{0.0};
};

/// Everything that changes while the DLO moves.
struct DloState {
  std::vector<Eigen::Vector3d> p_WN;  ///< Centre-line nodes, arc length 0 (V0) to length (V1).
  geometry::Pose X_WG{geometry::Pose::Identity()};  ///< Gripper pose.
  bool gripped{true};
  double time{0.0};  ///< s
};

/// Input of one step.
struct StepInput {
  geometry::Pose X_WD{geometry::Pose::Identity()};  ///< Device (target gripper) pose.
  bool grip{true};  ///< While true the gripper holds the DLO at arc length grasp.
  double dt{1e-3};  ///< s
};

/// The state of a DLO held at rest by a gripper at X_WG (the scene's initial state).
DloState MakeInitialState(const DloModel& model, const geometry::Pose& X_WG);

/// Advances `state` by input.dt. The rigid RLO follows the device pose kinematically while
/// gripped (the paper's prototype) and stays where it was released otherwise.
/// @pre input.X_WD is finite and input.dt > 0; state was made for `model`.
/// @throws std::exception if a precondition is violated.
void Step(const DloModel& model, const StepInput& input, DloState* state);

}  // namespace virep::dlo
