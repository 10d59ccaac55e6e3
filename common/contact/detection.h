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
/// (m), segments in order and objects in index order per segment. Segment j joins p_WN[j] and
/// p_WN[j + 1]. Only the objects near the DLO's bounding box (the scene's tree) are visited;
/// each is then rejected by its own box per segment before any narrow-phase query.
/// `candidates` is scratch (reused, no allocation once grown).
/// @pre p_WN.size() >= 2 and all finite. @throws std::exception otherwise.
/// Pure function; safe to call concurrently with distinct scratch.
void DetectProximities(const world::Scene& scene, const std::vector<Eigen::Vector3d>& p_WN,
                       double max_distance, std::vector<Proximity>* out, std::vector<int>* candidates);

}  // namespace virep::contact
