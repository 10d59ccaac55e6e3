// The world model of a teaching cell: posed convex objects, composed objects, and the DLO spec.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/base/check.h"
#include "common/base/status.h"
#include "common/geometry/convex_polyhedron.h"
#include "common/geometry/pose.h"
#include "common/world/object_tree.h"

namespace virep::world {

/// One rigid convex object. `shape` is in world coordinates.
struct SceneObject {
  int id{0};                ///< Positive, unique; printed in states (`E/F,7`).
  std::string name;
  std::string group;        ///< Composed-object name, or empty.
  geometry::ConvexPolyhedron shape;
  /// Coulomb friction of the DLO on this object (scene key "friction"); negative: the DLO
  /// model's defaults (0.6 static, 0.4 dynamic). 0 <= dynamic <= static.
  double friction_static{-1.0};
  double friction_dynamic{-1.0};
};

/// Largest friction coefficient a scene may give (rubber on rough surfaces stays below it).
inline constexpr double kMaxFriction = 2.0;

/// How the DLO is modelled and gripped. SI units.
struct DloSpec {
  std::string model{"rigid"};  ///< "rigid" (one-piece RLO) or "elastic".
  double length{0.2};          ///< m
  double radius{0.004};        ///< m
  int segments{1};
  double density{1100.0};        ///< kg/m^3
  double youngs_modulus{5e7};    ///< Pa
  double poisson{0.45};
  double grasp{0.2};             ///< Arc length (m) held by the gripper.
  geometry::Pose initial_gripper{geometry::Pose::Identity()};  ///< X_WG at scene open.
  // Elastic solver settings (optional in the scene file; 0 / negative = the default).
  std::string solver;      ///< "direct" or "gauss-seidel"; empty: the default (direct).
  int substeps{0};         ///< Substeps per 1 ms frame.
  int iterations{0};       ///< Newton steps (direct) or sweeps (Gauss-Seidel) per substep.
  double damping{-1.0};    ///< Velocity damping (1/s).
  bool inextensible{false};
  /// Rigid RLO as a 6-DOF proxy body with contacts (true, the default when unset) or the
  /// paper prototype's kinematic copy of the device pose (false).
  std::optional<bool> proxy;
};

/// Sane physical ranges of a scene (SI): a value outside is a mistake (units, a typo), refused.
struct SceneRanges {
  static constexpr double kMaxCoordinate = 1000.0;  ///< m, |x|, |y|, |z| of anything in a cell
  static constexpr double kMaxGravity = 100.0;      ///< m/s^2 (about 10 g)
  static constexpr double kMinLength = 1e-3, kMaxLength = 100.0;    ///< m, DLO length
  static constexpr double kMinRadius = 1e-5;                        ///< m
  static constexpr double kMinDensity = 1.0, kMaxDensity = 1e5;     ///< kg/m^3 (aerogel .. osmium x4)
  static constexpr double kMinYoungs = 1e2, kMaxYoungs = 1e13;      ///< Pa (gel .. diamond x10)
  static constexpr double kMaxDamping = 1e4;                        ///< 1/s
};

/// Checks that a DLO spec is physical and usable: known model and solver, length, radius
/// (below half the length), density and stiffness within SceneRanges, segments in [1, 1000]
/// (>= 2 elastic), Poisson ratio in (-1, 0.5), grasp in [0, length].
/// @returns InvalidArgument naming the field.
Status ValidateDloSpec(const DloSpec& spec);

/// Immutable scene. Thread safety: immutable after Make(); safe to share.
class Scene {
 public:
  VIREP_DEFAULT_COPY_AND_MOVE_AND_ASSIGN(Scene)

  /// Validates and builds a scene: ids positive and unique, DLO parameters physical, values
  /// within SceneRanges, the workspace (when given) a proper box around the initial gripper.
  /// @returns InvalidArgument naming the offending object or parameter.
  static Result<Scene> Make(std::string name, Eigen::Vector3d gravity,
                            std::vector<SceneObject> objects, DloSpec dlo,
                            std::optional<geometry::Aabb> workspace = std::nullopt);

  const std::string& name() const { return name_; }
  const Eigen::Vector3d& gravity() const { return gravity_; }
  const std::vector<SceneObject>& objects() const { return objects_; }
  const DloSpec& dlo() const { return dlo_; }
  /// Where the device may be (m, world frame): the scene's `workspace`, or the box around the
  /// objects and the initial gripper grown by max(1 m, 2 DLO lengths). A device pose outside
  /// is not a hand's (a unit mistake, a glitch): refused off-line, held live.
  const geometry::Aabb& workspace() const { return workspace_; }
  bool explicit_workspace() const { return explicit_workspace_; }
  /// The objects' bounding-volume tree (the broad phase of every tick).
  const ObjectTree& tree() const { return tree_; }
  /// Index into objects() of object `id`, or -1.
  int IndexOfId(int id) const;
  /// Diagonal of the bounding box of all objects (m); scales numerical tolerances.
  double diagonal() const { return diagonal_; }

  /// True if face `face` of object `object_index` is internal to its composed object at point
  /// p_W: another part of the same group has a coincident, opposite face whose polygon covers
  /// p_W (within `tolerance`, m). Internal features never produce contacts.
  bool IsFaceInternalAt(int object_index, int face, const Eigen::Vector3d& p_W,
                        double tolerance) const;
  /// True if any part of the face is covered by another part of the group.
  bool HasInternalRegion(int object_index, int face) const {
    return !coincident_[object_index][face].empty();
  }

  /// The same scene expressed in frame A, X_AW mapping W to A (objects, initial gripper and
  /// gravity), so that the physics is unchanged; for tests and for re-placing a cell.
  Scene Transformed(const geometry::Pose& X_AW) const;

 private:
  Scene() = default;
  void IndexGroups();  // Also builds tree_.

  std::string name_;
  Eigen::Vector3d gravity_{0, 0, -9.81};
  std::vector<SceneObject> objects_;
  DloSpec dlo_;
  double diagonal_{1.0};
  geometry::Aabb workspace_;
  ObjectTree tree_;
  bool explicit_workspace_{false};
  // coincident_[object][face] = (other object index, other face) pairs of the same group.
  std::vector<std::vector<std::vector<std::pair<int, int>>>> coincident_;
};

}  // namespace virep::world
