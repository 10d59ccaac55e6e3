#include "common/geometry/convex_polyhedron.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "common/geometry/internal/fcl_bridge.h"
#include "common/geometry/internal/hull.h"

namespace virep::geometry {

ConvexPolyhedron::~ConvexPolyhedron() = default;

Result<ConvexPolyhedron> ConvexPolyhedron::MakeBox(const Eigen::Vector3d& size, const Pose& X_WB) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(size[i]) || size[i] <= 1e-6) {
      std::ostringstream msg;
      msg << "box size must be finite and > 1e-6 m, got [" << size.transpose() << "]";
      return Status::InvalidArgument(msg.str());
    }
  }
  const Eigen::Vector3d h = 0.5 * size;
  std::vector<Eigen::Vector3d> v;
  // Vertex i has bit 0 = +x, bit 1 = +y, bit 2 = +z.
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p_B((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                              (i & 4) ? h.z() : -h.z());
    v.push_back(X_WB * p_B);
  }
  // Loops counter-clockwise seen from outside, in the documented face order.
  std::vector<std::vector<int>> loops = {
      {0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  return Build(std::move(v), std::move(loops));
}

Result<ConvexPolyhedron> ConvexPolyhedron::MakeFromVertices(
    const std::vector<Eigen::Vector3d>& points) {
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return Status::InvalidArgument("vertex " + std::to_string(i) + " is not finite");
    }
  }
  Result<std::vector<std::vector<int>>> loops = internal::ConvexHullFaces(points);
  if (!loops.ok()) return loops.status();

  // Keep only hull vertices, renumbered in input order so ids are stable.
  std::map<int, int> remap;
  for (const auto& loop : *loops) {
    for (int id : loop) remap.emplace(id, 0);
  }
  std::vector<Eigen::Vector3d> kept;
  for (auto& [input_id, new_id] : remap) {
    new_id = static_cast<int>(kept.size());
    kept.push_back(points[input_id]);
  }
  for (auto& loop : *loops) {
    for (int& id : loop) id = remap.at(id);
  }
  Result<ConvexPolyhedron> poly = Build(std::move(kept), std::move(*loops));
  if (!poly.ok()) return poly;

  // A listed vertex strictly inside the hull means the shape described is not convex.
  const double scale = (poly->aabb_.hi - poly->aabb_.lo).norm();
  for (size_t i = 0; i < points.size(); ++i) {
    if (remap.count(static_cast<int>(i))) continue;
    if (poly->SignedPlaneDistance(points[i]) < -1e-9 * std::max(1.0, scale)) {
      return Status::InvalidArgument("vertex " + std::to_string(i) +
                                     " lies inside the hull of the others: the shape is not convex");
    }
  }
  return poly;
}

Result<ConvexPolyhedron> ConvexPolyhedron::Build(std::vector<Eigen::Vector3d> vertices,
                                                 std::vector<std::vector<int>> loops) {
  ConvexPolyhedron poly;
  poly.vertices_ = std::move(vertices);
  const int nv = static_cast<int>(poly.vertices_.size());
  poly.aabb_.lo = poly.aabb_.hi = poly.vertices_.at(0);
  for (const auto& p : poly.vertices_) {
    poly.aabb_.lo = poly.aabb_.lo.cwiseMin(p);
    poly.aabb_.hi = poly.aabb_.hi.cwiseMax(p);
  }
  const double scale = (poly.aabb_.hi - poly.aabb_.lo).norm();
  const double plane_tol = 1e-9 * std::max(1.0, scale);

  // Faces: Newell normal (robust for slightly non-planar loops), then planarity check.
  std::map<std::pair<int, int>, int> directed;  // (a, b) -> face holding a->b.
  for (auto& loop : loops) {
    Face face;
    face.vertices = loop;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector3d& a = poly.vertices_[loop[i]];
      const Eigen::Vector3d& b = poly.vertices_[loop[(i + 1) % loop.size()]];
      n += a.cross(b);
    }
    if (n.norm() < 1e-15) return Status::InvalidArgument("degenerate face (zero area)");
    face.normal = n.normalized();
    face.offset = face.normal.dot(poly.vertices_[loop[0]]);
    for (int id : loop) {
      if (std::abs(face.normal.dot(poly.vertices_[id]) - face.offset) > 1e3 * plane_tol) {
        return Status::InvalidArgument("face is not planar");
      }
    }
    const int f = static_cast<int>(poly.faces_.size());
    for (size_t i = 0; i < loop.size(); ++i) {
      directed[{loop[i], loop[(i + 1) % loop.size()]}] = f;
      const Eigen::Vector3d& a = poly.vertices_[loop[i]];
      const Eigen::Vector3d& b = poly.vertices_[loop[(i + 1) % loop.size()]];
      face.edge_normals.push_back((b - a).cross(face.normal).normalized());  // counter-clockwise loop
    }
    poly.faces_.push_back(std::move(face));
  }

  // Edges: each undirected edge once, v[0] < v[1]; f[0] holds v[0]->v[1].
  std::map<std::pair<int, int>, int> edge_id;
  for (auto& face : poly.faces_) {
    const auto& loop = face.vertices;
    for (size_t i = 0; i < loop.size(); ++i) {
      const int a = loop[i], b = loop[(i + 1) % loop.size()];
      const auto key = std::minmax(a, b);
      auto it = edge_id.find(key);
      if (it == edge_id.end()) {
        Edge e;
        e.v[0] = key.first;
        e.v[1] = key.second;
        auto fa = directed.find({key.first, key.second});
        auto fb = directed.find({key.second, key.first});
        if (fa == directed.end() || fb == directed.end()) {
          return Status::InvalidArgument("surface is not closed (edge with one face)");
        }
        e.f[0] = fa->second;
        e.f[1] = fb->second;
        it = edge_id.emplace(key, static_cast<int>(poly.edges_.size())).first;
        poly.edges_.push_back(e);
      }
      face.edges.push_back(it->second);
    }
  }

  // Convexity: a closed surface of genus 0 (V - E + F = 2) that is convex at every edge (each
  // face's vertices on the inner side of its neighbours' planes) bounds a convex body: its Gauss
  // map covers the sphere once. O(edges x face size), where checking every vertex against every
  // face plane was quadratic (20 s for a 100,000-vertex hull).
  const long euler = static_cast<long>(nv) - static_cast<long>(poly.edges_.size()) + static_cast<long>(poly.faces_.size());
  if (euler != 2) {
    return Status::InvalidArgument("the surface is not a closed convex one (V - E + F = " + std::to_string(euler) + ")");
  }
  for (const Edge& e : poly.edges_) {
    for (int side = 0; side < 2; ++side) {
      const Face& plane = poly.faces_[e.f[side]];
      for (int id : poly.faces_[e.f[1 - side]].vertices) {
        if (plane.normal.dot(poly.vertices_[id]) - plane.offset > 1e3 * plane_tol) {
          return Status::InvalidArgument("the polyhedron is not convex");
        }
      }
    }
  }
  double volume = 0.0;
  for (const auto& face : poly.faces_) {
    const Eigen::Vector3d& a = poly.vertices_[face.vertices[0]];
    for (size_t i = 1; i + 1 < face.vertices.size(); ++i) {
      volume += a.dot(poly.vertices_[face.vertices[i]].cross(poly.vertices_[face.vertices[i + 1]]));
    }
  }
  volume /= 6.0;
  if (volume < 1e-12) {
    return Status::InvalidArgument("degenerate polyhedron (volume " + std::to_string(volume) +
                                   " m^3)");
  }

  poly.vertex_faces_.assign(nv, {});
  for (int f = 0; f < static_cast<int>(poly.faces_.size()); ++f) {
    for (int id : poly.faces_[f].vertices) poly.vertex_faces_[id].push_back(f);
  }
  Result<std::shared_ptr<const internal::FclConvex>> fcl = internal::FclConvex::Make(poly);
  if (!fcl.ok()) return fcl.status();
  poly.fcl_ = *fcl;
  return poly;
}

Eigen::Vector3d ConvexPolyhedron::EdgeDirection(int e) const {
  const Edge& edge = edges_.at(e);
  return (vertices_[edge.v[1]] - vertices_[edge.v[0]]).normalized();
}

double ConvexPolyhedron::SignedPlaneDistance(const Eigen::Vector3d& p, int* face) const {
  double best = -std::numeric_limits<double>::infinity();
  int best_face = -1;
  for (int f = 0; f < static_cast<int>(faces_.size()); ++f) {
    const double s = faces_[f].normal.dot(p) - faces_[f].offset;
    if (s > best) {
      best = s;
      best_face = f;
    }
  }
  if (face) *face = best_face;
  return best;
}

bool ConvexPolyhedron::FaceContainsProjection(int f, const Eigen::Vector3d& p,
                                              double tolerance) const {
  const Face& face = faces_.at(f);
  const auto& loop = face.vertices;
  for (size_t i = 0; i < loop.size(); ++i) {
    if (face.edge_normals[i].dot(p - vertices_[loop[i]]) > tolerance) return false;
  }
  return true;
}

ConvexPolyhedron ConvexPolyhedron::Transformed(const Pose& X_AW) const {
  std::vector<Eigen::Vector3d> v;
  v.reserve(vertices_.size());
  for (const auto& p : vertices_) v.push_back(X_AW * p);
  std::vector<std::vector<int>> loops;
  for (const auto& f : faces_) loops.push_back(f.vertices);
  // A rigid transform of a valid polyhedron is valid; failure here is a bug.
  Result<ConvexPolyhedron> out = Build(std::move(v), std::move(loops));
  VIREP_DEMAND(out.ok());
  return *std::move(out);
}

}  // namespace virep::geometry
