// A bounding-volume tree over the objects of a scene, so that a tick costs what the objects
// near the DLO cost, not what the whole cell holds (100,000 far boxes cost about what 100 do).
#pragma once

#include <vector>

#include "common/geometry/convex_polyhedron.h"

namespace virep::world {

/// Immutable after construction; safe to share.
class ObjectTree {
 public:
  ObjectTree() = default;
  /// One box per object, by object index.
  explicit ObjectTree(std::vector<geometry::Aabb> boxes);

  /// Sets `out` to the indices of the objects whose box, grown by `margin` (m), overlaps `box`,
  /// in ascending order (so callers visit objects in the same order as a loop over all of
  /// them). Allocates only when `out` must grow beyond what it held before.
  void Overlapping(const geometry::Aabb& box, double margin, std::vector<int>* out) const;

  size_t size() const { return boxes_.size(); }

 private:
  struct Node {
    geometry::Aabb box;
    int left{-1}, right{-1};  // Children (inner node) or -1.
    int first{0}, count{0};   // Range of order_ (leaf) when count > 0.
  };
  int Build(int first, int count);

  std::vector<geometry::Aabb> boxes_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace virep::world
