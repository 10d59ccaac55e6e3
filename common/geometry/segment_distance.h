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

/// How the narrow phase locates the closest feature.
enum class NarrowPhase {
  /// Exact search over the faces the segment is above when there are at most
  /// kExactFaceLimit of them (small polytopes such as boxes: a few face tests beat GJK's
  /// iterations); GJK (FCL/libccd) first for larger face sets.
  kAuto,
  kGjk,  ///< Always GJK first, then exact refinement near its witness point (baseline).
};
inline constexpr int kExactFaceLimit = 8;

/// Closest points between segment [a, b] and `poly`, or nullopt if the distance is certainly
/// larger than `max_distance` (m). A box test and the face planes reject far pairs; the closest
/// feature is then found by GJK (FCL/libccd) or, for a few candidate faces, directly (see
/// NarrowPhase); the exact point is computed on the candidate faces either way, so results are
/// exact to rounding and the feature holding p_WY can be identified with tight tolerances.
/// @pre a and b are finite.
/// @throws std::exception if a precondition is violated.
/// Pure function; safe to call concurrently.
std::optional<SegmentClosestPoints> SegmentToPolyhedron(const Eigen::Vector3d& a,
                                                        const Eigen::Vector3d& b,
                                                        const ConvexPolyhedron& poly,
                                                        double max_distance,
                                                        NarrowPhase mode = NarrowPhase::kAuto);

/// SegmentToPolyhedron(p, p, poly, max_distance, mode), bit for bit, in about half its work
/// (one end, one containment test per face): the rod's nodes are queried as points.
/// @pre p is finite. @throws std::exception if it is not.
std::optional<SegmentClosestPoints> PointToPolyhedron(const Eigen::Vector3d& p, const ConvexPolyhedron& poly,
                                                      double max_distance, NarrowPhase mode = NarrowPhase::kAuto);

/// Closest points of segments [p0, p1] and [q0, q1]: returns squared distance, sets s and t.
double ClosestPointsSegmentSegment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                   const Eigen::Vector3d& q0, const Eigen::Vector3d& q1,
                                   double* s, double* t);

}  // namespace virep::geometry
