#include "common/world/object_tree.h"

#include <algorithm>

namespace virep::world {

namespace {
constexpr int kLeafSize = 4;
constexpr int kMaxDepth = 128;  // A median split halves every level: 2^64 objects would fit.

geometry::Aabb Union(const geometry::Aabb& a, const geometry::Aabb& b) {
  return geometry::Aabb{a.lo.cwiseMin(b.lo), a.hi.cwiseMax(b.hi)};
}
}  // namespace

ObjectTree::ObjectTree(std::vector<geometry::Aabb> boxes) : boxes_(std::move(boxes)) {
  order_.resize(boxes_.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
  if (!boxes_.empty()) {
    nodes_.reserve(2 * boxes_.size() / kLeafSize + 2);
    Build(0, static_cast<int>(boxes_.size()));
  }
}

// Median split on the longest axis of the centroids: depth log2(n / kLeafSize).
int ObjectTree::Build(int first, int count) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{});
  geometry::Aabb box = boxes_[order_[first]];
  Eigen::Vector3d lo = (box.lo + box.hi) / 2, hi = lo;
  for (int i = first; i < first + count; ++i) {
    const geometry::Aabb& b = boxes_[order_[i]];
    box = Union(box, b);
    lo = lo.cwiseMin((b.lo + b.hi) / 2);
    hi = hi.cwiseMax((b.lo + b.hi) / 2);
  }
  nodes_[index].box = box;
  if (count <= kLeafSize) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                   [&](int a, int b) { return boxes_[a].lo[axis] + boxes_[a].hi[axis] < boxes_[b].lo[axis] + boxes_[b].hi[axis]; });
  const int left = Build(first, half);
  const int right = Build(first + half, count - half);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

void ObjectTree::Overlapping(const geometry::Aabb& box, double margin, std::vector<int>* out) const {
  out->clear();
  if (nodes_.empty()) return;
  int stack[kMaxDepth];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!node.box.Overlaps(box, margin)) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (boxes_[order_[i]].Overlaps(box, margin)) out->push_back(order_[i]);
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  std::sort(out->begin(), out->end());
}

}  // namespace virep::world
