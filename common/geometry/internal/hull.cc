#include "common/geometry/internal/hull.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Geometry>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace virep::geometry::internal {

Result<std::vector<std::vector<int>>> ConvexHullFaces(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) {
    return Status::InvalidArgument("a convex polyhedron needs at least 4 vertices, got " +
                                   std::to_string(points.size()));
  }
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const auto& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});

  qhT qh_storage;
  qhT* qh = &qh_storage;
  QHULL_LIB_CHECK
  qh_zero(qh, nullptr);
  // Qhull reports errors to a FILE*; keep them off stderr and return our own message instead.
  FILE* sink = std::fopen("/dev/null", "w");
  if (sink == nullptr) return Status::Internal("convex hull: cannot open /dev/null for Qhull");
  // Default options merge coplanar facets (C-0); "Qt" is deliberately absent so faces stay
  // polygons rather than triangles.
  char options[] = "qhull";
  const int exit_code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(),
                                     False, options, sink, sink);
  std::vector<std::vector<int>> loops;
  Status status;
  if (exit_code != 0) {
    status = Status::InvalidArgument(
        "convex hull failed: the vertices are degenerate (coplanar, collinear or coincident)");
  } else {
    facetT* facet;
    FORALLfacets {
      const Eigen::Vector3d n(facet->normal[0], facet->normal[1], facet->normal[2]);
      std::vector<int> ids;
      vertexT* vertex;
      vertexT** vertexp;
      FOREACHvertex_(facet->vertices) { ids.push_back(qh_pointid(qh, vertex->point)); }
      // Order the loop counter-clockwise about the outward normal.
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (int id : ids) centroid += points[id];
      centroid /= static_cast<double>(ids.size());
      const Eigen::Vector3d u = (points[ids[0]] - centroid).normalized();
      const Eigen::Vector3d w = n.cross(u);
      std::sort(ids.begin(), ids.end(), [&](int a, int b) {
        const Eigen::Vector3d da = points[a] - centroid, db = points[b] - centroid;
        return std::atan2(da.dot(w), da.dot(u)) < std::atan2(db.dot(w), db.dot(u));
      });
      // Start each loop at its smallest id so feature ids do not depend on Qhull's order.
      std::rotate(ids.begin(), std::min_element(ids.begin(), ids.end()), ids.end());
      loops.push_back(std::move(ids));
    }
    std::sort(loops.begin(), loops.end());
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  std::fclose(sink);
  if (!status.ok()) return status;
  return loops;
}

}  // namespace virep::geometry::internal
