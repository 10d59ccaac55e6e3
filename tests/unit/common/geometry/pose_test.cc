#include "common/geometry/pose.h"

#include <gtest/gtest.h>

namespace virep::geometry {
namespace {

// Eigen stores (x, y, z, w) but constructs from (w, x, y, z); our edges use [w, x, y, z].
GTEST_TEST(PoseTest, QuaternionOrderIsWxyz) {
  // 90 degrees about +z: [w, x, y, z] = [cos 45, 0, 0, sin 45].
  const double c = std::sqrt(0.5);
  Result<Pose> X = PoseFromPositionQuaternion({1, 2, 3}, {c, 0, 0, c});
  ASSERT_TRUE(X.ok());
  const Eigen::Vector3d x_rotated = X->linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_rotated.y(), 1.0, 1e-12);
  EXPECT_NEAR(X->translation().z(), 3.0, 0.0);
  const auto q = QuaternionWxyz(*X);
  EXPECT_NEAR(q[0], c, 1e-12);
  EXPECT_NEAR(q[3], c, 1e-12);
  EXPECT_NEAR(q[1], 0.0, 1e-12);
}

GTEST_TEST(PoseTest, RejectsNonUnitAndNonFiniteQuaternions) {
  EXPECT_FALSE(PoseFromPositionQuaternion({0, 0, 0}, {2, 0, 0, 0}).ok());
  EXPECT_FALSE(PoseFromPositionQuaternion({0, 0, 0}, {1.002, 0, 0, 0}).ok());
  EXPECT_TRUE(PoseFromPositionQuaternion({0, 0, 0}, {1.0005, 0, 0, 0}).ok());
  EXPECT_FALSE(PoseFromPositionQuaternion({0, 0, 0}, {NAN, 0, 0, 0}).ok());
  EXPECT_FALSE(PoseFromPositionQuaternion({INFINITY, 0, 0}, {1, 0, 0, 0}).ok());
}

}  // namespace
}  // namespace virep::geometry
