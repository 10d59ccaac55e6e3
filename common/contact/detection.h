// Contact detection: closest points between every DLO segment and every nearby object.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "common/geometry/segment_distance.h"
#include "common/world/scene.h"

namespace virep::contact {

/// A DLO segment within the search margin of an object.
struct Proximity {
  int object_index{-1};
  int segment{0};
  geometry::SegmentClosestPoints closest;
};

/// Appends to `out` every (segment, object) pair whose axis distance is at most `max_distance`
/// (m). Segment j joins p_WN[j] and p_WN[j + 1]. Far objects are rejected by their bounding
/// box before any narrow-phase query.
/// @pre p_WN.size() >= 2 and all finite. @throws std::exception otherwise.
/// Pure function; safe to call concurrently.
void DetectProximities(const world::Scene& scene, const std::vector<Eigen::Vector3d>& p_WN,
                       double max_distance, std::vector<Proximity>* out);

}  // namespace virep::contact
