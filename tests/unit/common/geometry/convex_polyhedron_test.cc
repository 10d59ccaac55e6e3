#include "common/geometry/convex_polyhedron.h"

#include <random>

#include <gtest/gtest.h>

namespace virep::geometry {
namespace {

Pose ArbitraryPose() {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return MakePose({0.3, -0.2, 0.5}, R);
}

// Euler's formula, outward normals, closed edges: a valid B-rep of a box.
GTEST_TEST(ConvexPolyhedronTest, BoxIsAValidBrepWithOutwardNormals) {
  const Pose X = ArbitraryPose();
  Result<ConvexPolyhedron> box = ConvexPolyhedron::MakeBox({0.1, 0.2, 0.3}, X);
  ASSERT_TRUE(box.ok()) << box.status().ToString();
  EXPECT_EQ(box->vertices().size(), 8u);
  EXPECT_EQ(box->edges().size(), 12u);
  EXPECT_EQ(box->faces().size(), 6u);
  const Eigen::Vector3d center = X.translation();
  for (const Face& f : box->faces()) {
    EXPECT_GT(f.normal.dot(center) - f.offset, -0.2);  // Center is inside ...
    EXPECT_LT(f.normal.dot(center) - f.offset, 0.0);   // ... below every face.
  }
  // Face order is -x, +x, -y, +y, -z, +z of the box frame.
  EXPECT_NEAR(box->faces()[5].normal.dot(X.linear().col(2)), 1.0, 1e-12);
  EXPECT_NEAR(box->faces()[0].normal.dot(X.linear().col(0)), -1.0, 1e-12);
  for (const Edge& e : box->edges()) {
    EXPECT_NE(e.f[0], e.f[1]);
    EXPECT_GE(e.f[0], 0);
  }
  for (size_t v = 0; v < box->vertices().size(); ++v) {
    EXPECT_EQ(box->vertex_faces(static_cast<int>(v)).size(), 3u);
  }
}

GTEST_TEST(ConvexPolyhedronTest, HullMergesCoplanarFacetsAndIsStable) {
  // A unit cube given as 8 vertices plus a face-centre point (on the boundary: allowed).
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  pts.emplace_back(0.5, 0.5, 1.0);
  Result<ConvexPolyhedron> a = ConvexPolyhedron::MakeFromVertices(pts);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->faces().size(), 6u);  // Quads, not triangles.
  EXPECT_EQ(a->vertices().size(), 8u);
  Result<ConvexPolyhedron> b = ConvexPolyhedron::MakeFromVertices(pts);
  ASSERT_TRUE(b.ok());
  for (size_t f = 0; f < a->faces().size(); ++f) {
    EXPECT_EQ(a->faces()[f].vertices, b->faces()[f].vertices);
  }
}

GTEST_TEST(ConvexPolyhedronTest, WedgeFromVertices) {
  Result<ConvexPolyhedron> w =
      ConvexPolyhedron::MakeFromVertices({{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}});
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w->faces().size(), 4u);
  EXPECT_EQ(w->edges().size(), 6u);
}

GTEST_TEST(ConvexPolyhedronTest, RejectsDegenerateAndNonConvexInput) {
  // Flat: all points in one plane.
  EXPECT_FALSE(ConvexPolyhedron::MakeFromVertices({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}).ok());
  // Too few points.
  EXPECT_FALSE(ConvexPolyhedron::MakeFromVertices({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}).ok());
  // Coincident points.
  EXPECT_FALSE(ConvexPolyhedron::MakeFromVertices({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}).ok());
  // A listed vertex strictly inside: the described shape is not convex.
  Result<ConvexPolyhedron> dent = ConvexPolyhedron::MakeFromVertices(
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.1, 0.1, 0.1}});
  ASSERT_FALSE(dent.ok());
  EXPECT_NE(dent.status().message().find("not convex"), std::string::npos);
  // Non-finite.
  EXPECT_FALSE(ConvexPolyhedron::MakeFromVertices({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, NAN}}).ok());
  EXPECT_FALSE(ConvexPolyhedron::MakeBox({0.1, 0.0, 0.1}, Pose::Identity()).ok());
  EXPECT_FALSE(ConvexPolyhedron::MakeBox({0.1, -1, 0.1}, Pose::Identity()).ok());
}

GTEST_TEST(ConvexPolyhedronTest, FaceContainsProjectionHonoursTolerance) {
  Result<ConvexPolyhedron> box = ConvexPolyhedron::MakeBox({0.2, 0.2, 0.2}, Pose::Identity());
  ASSERT_TRUE(box.ok());
  const int top = 5;
  EXPECT_TRUE(box->FaceContainsProjection(top, {0.0999, 0, 5}, 0.0));
  EXPECT_FALSE(box->FaceContainsProjection(top, {0.1001, 0, 5}, 0.0));
  EXPECT_TRUE(box->FaceContainsProjection(top, {0.1001, 0, 5}, 2e-4));
}

GTEST_TEST(ConvexPolyhedronTest, TransformedMovesEveryFeature) {
  Result<ConvexPolyhedron> box = ConvexPolyhedron::MakeBox({0.1, 0.2, 0.3}, Pose::Identity());
  ASSERT_TRUE(box.ok());
  const Pose X = ArbitraryPose();
  const ConvexPolyhedron moved = box->Transformed(X);
  for (size_t f = 0; f < moved.faces().size(); ++f) {
    EXPECT_NEAR((moved.faces()[f].normal - X.linear() * box->faces()[f].normal).norm(), 0, 1e-12);
  }
}

}  // namespace
}  // namespace virep::geometry
