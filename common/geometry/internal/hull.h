// Convex hull through Qhull (libqhull_r); only hull.cc includes Qhull.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "common/base/status.h"

namespace virep::geometry::internal {

/// Hull of `points`: for each face, a loop of indices into `points`, counter-clockwise seen
/// from outside. Coplanar facets are merged into one face.
Result<std::vector<std::vector<int>>> ConvexHullFaces(const std::vector<Eigen::Vector3d>& points);

}  // namespace virep::geometry::internal
