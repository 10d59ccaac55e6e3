// The only door to FCL/libccd: our types in, our types out. Only fcl_bridge.cc includes FCL.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "common/base/status.h"

namespace virep::geometry {
class ConvexPolyhedron;
}

namespace virep::geometry::internal {

/// What FCL reports for a segment (as a capsule of negligible radius) against a polyhedron.
struct FclDistance {
  double distance{0.0};                            ///< m; 0 when touching or overlapping.
  Eigen::Vector3d p_segment{Eigen::Vector3d::Zero()};  ///< Nearest point on the segment.
  Eigen::Vector3d p_polyhedron{Eigen::Vector3d::Zero()};  ///< Nearest point on the solid.
  bool failed{false};  ///< FCL threw; the caller must not use the points.
};

/// FCL's Convex built from a ConvexPolyhedron. Immutable; thread-compatible (each query
/// builds its own FCL request and result).
class FclConvex {
 public:
  ~FclConvex();
  FclConvex(const FclConvex&) = delete;
  FclConvex& operator=(const FclConvex&) = delete;

  static Result<std::shared_ptr<const FclConvex>> Make(const ConvexPolyhedron& poly);

  /// Distance from segment [a, b] to the solid, GJK through libccd with distance_tolerance 1e-9
  /// (FCL's default tolerance over-reports clearance by millimetres).
  FclDistance SegmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

 private:
  struct Impl;
  explicit FclConvex(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace virep::geometry::internal
