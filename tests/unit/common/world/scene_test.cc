#include "common/world/scene.h"

#include <gtest/gtest.h>

#include "tests/utilities/scenes.h"

namespace virep::world {
namespace {

using testing::Box;

// Two parts of one group stacked: the lower part's top face is internal where the upper part
// covers it, and exposed elsewhere.
GTEST_TEST(SceneTest, InternalFacesOfComposedObjects) {
  Scene scene = testing::MakeScene({Box(3, {0.1, 0.3, 0.04}, {0, 0, 0.02}, "plate"),
                                    Box(4, {0.1, 0.1, 0.06}, {0, -0.1, 0.07}, "plate"),
                                    Box(9, {0.1, 0.1, 0.06}, {0, 0.1, 0.07})});
  const int lower = scene.IndexOfId(3), upper = scene.IndexOfId(4);
  const int top = 5, bottom = 4;
  const double tol = 1e-6;
  EXPECT_TRUE(scene.HasInternalRegion(lower, top));
  EXPECT_TRUE(scene.IsFaceInternalAt(lower, top, {0.0, -0.1, 0.04}, tol));
  EXPECT_FALSE(scene.IsFaceInternalAt(lower, top, {0.0, 0.0, 0.04}, tol));
  EXPECT_TRUE(scene.IsFaceInternalAt(upper, bottom, {0.0, -0.1, 0.04}, tol));
  // Object 9 touches the same plane but is not in the group: never internal.
  const int other = scene.IndexOfId(9);
  EXPECT_FALSE(scene.HasInternalRegion(other, bottom));
  EXPECT_FALSE(scene.IsFaceInternalAt(lower, top, {0.0, 0.1, 0.04}, tol));
  // The same holds after a rigid motion of the whole scene.
  const Scene moved = scene.Transformed(testing::ArbitraryPose_AW());
  EXPECT_TRUE(moved.IsFaceInternalAt(lower, top, testing::ArbitraryPose_AW() * Eigen::Vector3d(0, -0.1, 0.04), tol));
  EXPECT_FALSE(moved.IsFaceInternalAt(lower, top, testing::ArbitraryPose_AW() * Eigen::Vector3d(0, 0, 0.04), tol));
}

GTEST_TEST(SceneTest, RejectsDuplicateIdsAndBadDlo) {
  DloSpec dlo;
  auto r = Scene::Make("x", {0, 0, -9.81}, {Box(1, {1, 1, 1}, {0, 0, 0}), Box(1, {1, 1, 1}, {3, 0, 0})}, dlo);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("duplicate"), std::string::npos);
  EXPECT_FALSE(Scene::Make("x", {0, 0, -9.81}, {Box(0, {1, 1, 1}, {0, 0, 0})}, dlo).ok());
  for (auto mutate : std::vector<void (*)(DloSpec&)>{
           [](DloSpec& d) { d.length = -1; }, [](DloSpec& d) { d.radius = 0; },
           [](DloSpec& d) { d.grasp = 5; }, [](DloSpec& d) { d.segments = 0; },
           [](DloSpec& d) { d.model = "foam"; }, [](DloSpec& d) { d.poisson = 0.7; },
           [](DloSpec& d) { d.density = NAN; }}) {
    DloSpec bad;
    mutate(bad);
    EXPECT_FALSE(Scene::Make("x", {0, 0, -9.81}, {}, bad).ok());
  }
}

}  // namespace
}  // namespace virep::world
