#include "common/geometry/segment_distance.h"

#include <random>

#include <gtest/gtest.h>

namespace virep::geometry {
namespace {

// Reference: exact point-to-convex distance via dense sampling of the segment plus the
// projection of each sample onto the polyhedron (by enumerating faces, edges and vertices).
double PointToPolyhedron(const Eigen::Vector3d& p, const ConvexPolyhedron& poly) {
  if (poly.SignedPlaneDistance(p) <= 0) return 0.0;
  double best = 1e9;
  for (int f = 0; f < static_cast<int>(poly.faces().size()); ++f) {
    const Face& face = poly.faces()[f];
    const Eigen::Vector3d q = p - (face.normal.dot(p) - face.offset) * face.normal;
    if (poly.FaceContainsProjection(f, q, 0.0)) best = std::min(best, (p - q).norm());
  }
  for (const Edge& e : poly.edges()) {
    const Eigen::Vector3d a = poly.vertices()[e.v[0]], b = poly.vertices()[e.v[1]];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (a + t * (b - a))).norm());
  }
  return best;
}

// Random rotated boxes and hull polyhedra, random segments 0.1-50 mm away: the result must
// match the sampled reference to better than the sampling error and never over-report.
GTEST_TEST(SegmentToPolyhedronTest, MatchesReferenceOnRandomConfigurations) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
    const Pose X = MakePose({0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)}, R);
    Result<ConvexPolyhedron> poly =
        trial % 2 ? ConvexPolyhedron::MakeBox({0.15, 0.10, 0.25}, X)
                  : ConvexPolyhedron::MakeFromVertices(
                        {X * Eigen::Vector3d(0, 0, 0), X * Eigen::Vector3d(0.2, 0, 0),
                         X * Eigen::Vector3d(0, 0.15, 0), X * Eigen::Vector3d(0, 0, 0.1),
                         X * Eigen::Vector3d(0.1, 0.1, 0.08)});
    ASSERT_TRUE(poly.ok());
    const Eigen::Vector3d a = X.translation() + 0.4 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d b = a + 0.1 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    auto cp = SegmentToPolyhedron(a, b, *poly, 10.0);
    ASSERT_TRUE(cp.has_value());
    if (cp->penetrating) continue;
    double ref = 1e9;
    constexpr int kSamples = 4000;
    for (int k = 0; k <= kSamples; ++k) {
      ref = std::min(ref, PointToPolyhedron(a + (b - a) * (double(k) / kSamples), *poly));
    }
    // Sampling over-estimates by at most half a sample spacing (~0.02 mm here).
    EXPECT_LE(cp->distance, ref + 1e-9) << "trial " << trial;
    EXPECT_GE(cp->distance, ref - 2e-5) << "trial " << trial;
    // The reported points realise the distance and p_WY lies on the surface.
    EXPECT_NEAR((cp->p_WX - cp->p_WY).norm(), cp->distance, 1e-9);
    EXPECT_NEAR(poly->SignedPlaneDistance(cp->p_WY), 0.0, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

GTEST_TEST(SegmentToPolyhedronTest, FarObjectsAreRejectedAndPenetrationIsFlagged) {
  Result<ConvexPolyhedron> box = ConvexPolyhedron::MakeBox({0.1, 0.1, 0.1}, Pose::Identity());
  ASSERT_TRUE(box.ok());
  EXPECT_FALSE(SegmentToPolyhedron({1, 1, 1}, {1.1, 1, 1}, *box, 0.01).has_value());
  // 4 mm above the top face, limit 5 mm: found, distance 4 mm, closest point on the face.
  auto near = SegmentToPolyhedron({-0.02, 0, 0.054}, {0.02, 0.0, 0.054}, *box, 0.005);
  ASSERT_TRUE(near.has_value());
  EXPECT_NEAR(near->distance, 0.004, 1e-12);
  EXPECT_NEAR(near->p_WY.z(), 0.05, 1e-12);
  // Through the box: penetration with a negative distance.
  auto through = SegmentToPolyhedron({-0.2, 0, 0.04}, {0.2, 0, 0.04}, *box, 0.005);
  ASSERT_TRUE(through.has_value());
  EXPECT_TRUE(through->penetrating);
  EXPECT_LT(through->distance, 0.0);
  EXPECT_THROW(SegmentToPolyhedron({NAN, 0, 0}, {0, 0, 0}, *box, 1.0), std::exception);
}

GTEST_TEST(SegmentSegmentTest, ParallelAndCrossing) {
  double s, t;
  EXPECT_NEAR(ClosestPointsSegmentSegment({0, 0, 0}, {1, 0, 0}, {0.5, -1, 1}, {0.5, 1, 1}, &s, &t),
              1.0, 1e-15);
  EXPECT_NEAR(s, 0.5, 1e-15);
  EXPECT_NEAR(t, 0.5, 1e-15);
  EXPECT_NEAR(ClosestPointsSegmentSegment({0, 0, 0}, {1, 0, 0}, {2, 0, 1}, {3, 0, 1}, &s, &t),
              2.0, 1e-15);
}

}  // namespace
}  // namespace virep::geometry
