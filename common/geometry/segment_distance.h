// Exact closest points between a DLO segment axis and a convex polyhedron.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "common/geometry/convex_polyhedron.h"

namespace virep::geometry {

/// Closest points between segment [a, b] and a convex solid, all in the solid's frame (world).
struct SegmentClosestPoints {
  /// Axis-to-solid distance (m). Negative when the axis enters the solid: then it is minus the
  /// depth of the deepest sampled axis point below its nearest face plane.
  double distance{0.0};
  double t{0.0};                                   ///< p_WX = a + t (b - a), t in [0, 1].
  Eigen::Vector3d p_WX{Eigen::Vector3d::Zero()};   ///< Point on the segment.
  Eigen::Vector3d p_WY{Eigen::Vector3d::Zero()};   ///< Point on the solid's surface.
  bool penetrating{false};
  bool fcl_failed{false};  ///< FCL threw; the exact search over all faces was used instead.
};

/// Closest points between segment [a, b] and `poly`, or nullopt if the distance is certainly
/// larger than `max_distance` (m). The broad phase (AABB test) and FCL's GJK (libccd) find the
/// neighbourhood; the exact point is then computed on the candidate faces, so results are exact
/// to rounding and the feature holding p_WY can be identified with tight tolerances.
/// @pre a and b are finite.
/// @throws std::exception if a precondition is violated.
/// Pure function; safe to call concurrently.
std::optional<SegmentClosestPoints> SegmentToPolyhedron(const Eigen::Vector3d& a,
                                                        const Eigen::Vector3d& b,
                                                        const ConvexPolyhedron& poly,
                                                        double max_distance);

/// Closest points of segments [p0, p1] and [q0, q1]: returns squared distance, sets s and t.
double ClosestPointsSegmentSegment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                   const Eigen::Vector3d& q0, const Eigen::Vector3d& q1,
                                   double* s, double* t);

}  // namespace virep::geometry
