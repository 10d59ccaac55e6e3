// A rigid convex polyhedron as a boundary representation with stable feature ids.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "common/base/check.h"
#include "common/base/status.h"
#include "common/geometry/pose.h"

namespace virep::geometry {

namespace internal {
class FclConvex;  // Defined in internal/fcl_bridge.cc; keeps FCL out of this header.
}

/// A planar face: vertex loop counter-clockwise seen from outside, outward unit normal and
/// offset, so the face's plane is {x : normal·x = offset} and the solid is normal·x <= offset.
struct Face {
  std::vector<int> vertices;
  std::vector<int> edges;  ///< Edge ids of the loop, edges[i] joins vertices[i], vertices[i+1].
  Eigen::Vector3d normal{Eigen::Vector3d::UnitZ()};
  double offset{0.0};
  /// In-plane outward unit normal of edge i (vertices[i] -> vertices[i+1]), for the
  /// containment test on the haptic path (computed once at Build).
  std::vector<Eigen::Vector3d> edge_normals;
};

/// An edge joining vertices v[0], v[1], shared by faces f[0] and f[1].
struct Edge {
  int v[2]{-1, -1};
  int f[2]{-1, -1};
};

/// Axis-aligned bounding box in the polyhedron's frame (world for scene objects).
struct Aabb {
  Eigen::Vector3d lo{Eigen::Vector3d::Zero()};
  Eigen::Vector3d hi{Eigen::Vector3d::Zero()};
  /// True if the boxes, each grown by `margin` (m), overlap.
  bool Overlaps(const Aabb& other, double margin) const {
    return (lo.array() - margin <= other.hi.array()).all() &&
           (other.lo.array() - margin <= hi.array()).all();
  }
};

/// The bounding box of points (a DLO's nodes). @pre !points.empty().
inline Aabb BoundsOf(const std::vector<Eigen::Vector3d>& points) {
  Aabb box{points.front(), points.front()};
  for (const auto& p : points) {
    box.lo = box.lo.cwiseMin(p);
    box.hi = box.hi.cwiseMax(p);
  }
  return box;
}

/// Immutable convex polyhedron. Feature ids (indices into vertices(), edges(), faces()) are
/// stable: the same input always gives the same ids. Coordinates are in one frame (the world
/// frame for scene objects). Thread safety: immutable after Make*(); safe to share.
class ConvexPolyhedron {
 public:
  VIREP_DEFAULT_COPY_AND_MOVE_AND_ASSIGN(ConvexPolyhedron)
  ~ConvexPolyhedron();

  /// A box of full extents `size` (m) posed at X_WB. Faces are ordered -x, +x, -y, +y, -z, +z
  /// of the box frame. @returns InvalidArgument unless every extent is finite and > 1e-6 m.
  static Result<ConvexPolyhedron> MakeBox(const Eigen::Vector3d& size, const Pose& X_WB);

  /// The convex hull of `points` (computed by Qhull, coplanar facets merged).
  /// @returns InvalidArgument if points are too few, not finite, degenerate (flat: volume below
  ///          1e-12 m^3) or not in convex position (a point strictly inside the hull means the
  ///          described shape is not convex).
  static Result<ConvexPolyhedron> MakeFromVertices(const std::vector<Eigen::Vector3d>& points);

  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  const std::vector<Face>& faces() const { return faces_; }
  const std::vector<Edge>& edges() const { return edges_; }
  /// Faces incident to vertex v, in no particular order.
  const std::vector<int>& vertex_faces(int v) const { return vertex_faces_[v]; }
  const Aabb& aabb() const { return aabb_; }
  /// Unit direction of edge e, from v[0] to v[1].
  Eigen::Vector3d EdgeDirection(int e) const;
  /// Largest signed plane distance max_f (normal_f·p - offset_f): > 0 outside, <= 0 inside.
  double SignedPlaneDistance(const Eigen::Vector3d& p, int* face = nullptr) const;
  /// True if p lies in the closed polygon of face f, up to `tolerance` (m), ignoring the
  /// distance to the face's plane.
  bool FaceContainsProjection(int f, const Eigen::Vector3d& p, double tolerance) const;
  /// The same solid transformed by X_AW (vertices, normals, offsets).
  ConvexPolyhedron Transformed(const Pose& X_AW) const;

  /// The FCL representation (built once; shared between copies because it is immutable).
  const internal::FclConvex& fcl() const { return *fcl_; }

 private:
  ConvexPolyhedron() = default;
  static Result<ConvexPolyhedron> Build(std::vector<Eigen::Vector3d> vertices,
                                        std::vector<std::vector<int>> loops);

  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Face> faces_;
  std::vector<Edge> edges_;
  std::vector<std::vector<int>> vertex_faces_;
  Aabb aabb_;
  std::shared_ptr<const internal::FclConvex> fcl_;
};

}  // namespace virep::geometry
