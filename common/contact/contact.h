// Contact-state vocabulary: single contacts between the DLO and a convex object, their
// classes (after Henrich99, `contact-states.md` §2) and the pipeline's tolerances.
#pragma once

#include <string>

#include <Eigen/Core>

namespace virep::contact {

/// DLO feature: an end vertex (V0 at arc length 0, V1 at the far end) or the body (E).
enum class DloFeature { kV0, kV1, kE };
/// Obstacle feature kind. The numeric order is the canonical sort order F < E < V.
enum class FeatureKind { kFace = 0, kEdge = 1, kVertex = 2 };
/// Single-contact classes. E/E-1: body lined up with an edge (unstable); E/E-2: crossing it.
enum class ContactClass { kVF, kVE, kVV, kEF, kEE1, kEE2, kEV };

/// "V/F", "E/E-1", ...
const char* ClassName(ContactClass cls);
/// Stable classes persist under small perturbations: V/F, E/F, E/E-2 (`contact-states.md` §6.6).
bool IsStable(ContactClass cls);
inline bool IsVertexClass(ContactClass c) {
  return c == ContactClass::kVF || c == ContactClass::kVE || c == ContactClass::kVV;
}

/// Tolerances of detection, classification and selection (`contact-states.md` §6.2). SI units.
struct ContactParams {
  double delta_on{0.5e-3};   ///< Gap (m) below which a new contact appears.
  double delta_off{1.0e-3};  ///< Gap (m) above which an existing contact disappears.
  double theta_n{10.0 * M_PI / 180.0};   ///< Snapping angle for F/E/V and DLO V/E (rad).
  double theta_par{5.0 * M_PI / 180.0};  ///< Alignment angle for E/E-1 (rad).
  double mu{2.0 * M_PI / 180.0};         ///< Label hysteresis margin (rad).
  double eps_pos_rel{1e-6};  ///< Active-face tolerance as a fraction of the scene diagonal.
};

/// One classified contact between DLO segment `segment` and object `object_id`.
struct SingleContact {
  int object_index{-1};  ///< Index into Scene::objects().
  int object_id{0};
  int segment{0};
  DloFeature dlo{DloFeature::kE};
  FeatureKind kind{FeatureKind::kFace};
  int feature{-1};  ///< Face, edge or vertex id in the object's B-rep.
  ContactClass cls{ContactClass::kEF};
  bool line{false};       ///< E/F only: the segment lies parallel to the face (within theta_n).
  double gap{0.0};        ///< Surface gap (m): axis distance minus radius; negative = overlap.
  double arc_length{0.0}; ///< Arc length (m) of the contact point on the DLO.
  Eigen::Vector3d p_WX{Eigen::Vector3d::Zero()};  ///< Contact point on the DLO axis.
  Eigen::Vector3d p_WY{Eigen::Vector3d::Zero()};  ///< Contact point on the object.
  Eigen::Vector3d n_W{Eigen::Vector3d::UnitZ()};  ///< Contact normal, object -> DLO.
  /// "V/F,7"-style label of this contact.
  std::string Label() const;
};

}  // namespace virep::contact
