#include "common/world/object_tree.h"

#include <random>

#include <gtest/gtest.h>

namespace virep::world {
namespace {

// The rule: the query returns exactly the boxes a loop over all of them finds, ascending.
GTEST_TEST(ObjectTreeTest, OverlappingEqualsTheBruteForceLoop) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-5, 5), size(0.001, 0.5), margin(0, 0.2);
  for (const int n : {0, 1, 3, 4, 5, 17, 1000}) {
    std::vector<geometry::Aabb> boxes;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d lo(pos(rng), pos(rng), pos(rng));
      boxes.push_back({lo, lo + Eigen::Vector3d(size(rng), size(rng), size(rng))});
    }
    boxes.push_back(boxes.empty() ? geometry::Aabb{} : boxes.front());  // A duplicate box.
    const ObjectTree tree(boxes);
    std::vector<int> got;
    for (int q = 0; q < 200; ++q) {
      const Eigen::Vector3d lo(pos(rng), pos(rng), pos(rng));
      const geometry::Aabb query{lo, lo + Eigen::Vector3d(size(rng), size(rng), size(rng)) * 4};
      const double m = margin(rng);
      std::vector<int> expected;
      for (size_t i = 0; i < boxes.size(); ++i) {
        if (boxes[i].Overlaps(query, m)) expected.push_back(static_cast<int>(i));
      }
      tree.Overlapping(query, m, &got);
      ASSERT_EQ(got, expected) << "n = " << n << ", query " << q;
    }
  }
}

// Touching within the margin counts; a micron beyond it does not.
GTEST_TEST(ObjectTreeTest, TheMarginIsInclusive) {
  const ObjectTree tree({{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)}});
  std::vector<int> got;
  tree.Overlapping({Eigen::Vector3d(1.5, 0, 0), Eigen::Vector3d(2, 1, 1)}, 0.5, &got);
  EXPECT_EQ(got, std::vector<int>{0});
  tree.Overlapping({Eigen::Vector3d(1.5 + 1e-6, 0, 0), Eigen::Vector3d(2, 1, 1)}, 0.5, &got);
  EXPECT_TRUE(got.empty());
}

}  // namespace
}  // namespace virep::world
