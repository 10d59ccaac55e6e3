#include "common/geometry/segment_distance.h"

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace virep::geometry {
namespace {

// Reference: exact point-to-convex distance via dense sampling of the segment plus the
// projection of each sample onto the polyhedron (by enumerating faces, edges and vertices).
double ReferenceDistance(const Eigen::Vector3d& p, const ConvexPolyhedron& poly) {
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

Eigen::Matrix3d RandomRotation(std::mt19937& rng, std::uniform_real_distribution<double>& u) {
  return Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
}

// Random rotated boxes, small hulls and many-faced hulls (where kAuto runs GJK first), random
// segments 0.1-50 mm away: both narrow phases must match the sampled reference to better than
// the sampling error, never over-report, and agree with each other to rounding.
GTEST_TEST(SegmentToPolyhedronTest, MatchesReferenceOnRandomConfigurations) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0, many_faced = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Matrix3d R = RandomRotation(rng, u);
    const Pose X = MakePose({0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)}, R);
    std::vector<Eigen::Vector3d> points;
    if (trial % 3 == 1) {
      points = {X * Eigen::Vector3d(0, 0, 0), X * Eigen::Vector3d(0.2, 0, 0),
                X * Eigen::Vector3d(0, 0.15, 0), X * Eigen::Vector3d(0, 0, 0.1),
                X * Eigen::Vector3d(0.1, 0.1, 0.08)};
    } else if (trial % 3 == 2) {
      // Points on an ellipsoid are in convex position: every one is a hull vertex.
      for (int k = 0; k < 30; ++k) {
        const Eigen::Vector3d d = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
        points.push_back(X * Eigen::Vector3d(0.15 * d.x(), 0.1 * d.y(), 0.2 * d.z()));
      }
    }
    Result<ConvexPolyhedron> poly = points.empty()
                                        ? ConvexPolyhedron::MakeBox({0.15, 0.10, 0.25}, X)
                                        : ConvexPolyhedron::MakeFromVertices(points);
    ASSERT_TRUE(poly.ok());
    const Eigen::Vector3d a = X.translation() + 0.4 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d b = a + 0.1 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    auto cp = SegmentToPolyhedron(a, b, *poly, 10.0);
    auto gjk = SegmentToPolyhedron(a, b, *poly, 10.0, NarrowPhase::kGjk);
    ASSERT_TRUE(cp.has_value());
    ASSERT_TRUE(gjk.has_value());
    EXPECT_EQ(cp->penetrating, gjk->penetrating);
    if (cp->penetrating) continue;
    many_faced += poly->faces().size() > static_cast<size_t>(kExactFaceLimit);
    EXPECT_NEAR(cp->distance, gjk->distance, 1e-9) << "trial " << trial;
    double ref = 1e9;
    constexpr int kSamples = 4000;
    for (int k = 0; k <= kSamples; ++k) {
      ref = std::min(ref, ReferenceDistance(a + (b - a) * (double(k) / kSamples), *poly));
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
  EXPECT_GT(many_faced, 50);
}

// A cable lies on a box: segments just over its top face (the haptic path's usual case, which
// skips the face's edges), tilted, and segments whose one end passes beyond the face's border
// and below its plane, where an edge is nearest: the distance and the points of the sampled
// reference.
GTEST_TEST(SegmentToPolyhedronTest, SegmentsOverAFaceAndAcrossItsBorderMatchTheReference) {
  const ConvexPolyhedron box = ConvexPolyhedron::MakeBox({0.2, 0.2, 0.1}, MakePose({0, 0, -0.05})).value();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int over = 0, across = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const bool cross = trial % 2 == 1;
    const Eigen::Vector3d a(0.09 * u(rng), 0.09 * u(rng), 0.004 + 0.002 * u(rng));
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), 0.0).normalized();
    // Over: the other end within the face, up to 1 mm higher or lower. Across: beyond the
    // border (x or y > 0.1) and down to 6 mm below the top plane.
    const Eigen::Vector3d b = cross ? Eigen::Vector3d(a + 0.3 * dir + Eigen::Vector3d(0, 0, -0.005 * (1.2 + u(rng))))
                                    : Eigen::Vector3d(a + 0.005 * dir + Eigen::Vector3d(0, 0, 0.001 * u(rng)));
    auto cp = SegmentToPolyhedron(a, b, box, 1.0);
    ASSERT_TRUE(cp.has_value());
    if (cp->penetrating) continue;
    double ref = 1e9;
    constexpr int kSamples = 4000;
    for (int k = 0; k <= kSamples; ++k) ref = std::min(ref, ReferenceDistance(a + (b - a) * (double(k) / kSamples), box));
    EXPECT_LE(cp->distance, ref + 1e-9) << "trial " << trial;
    EXPECT_GE(cp->distance, ref - 1e-4 * (b - a).norm()) << "trial " << trial;
    EXPECT_NEAR((cp->p_WX - cp->p_WY).norm(), cp->distance, 1e-9);
    EXPECT_NEAR(box.SignedPlaneDistance(cp->p_WY), 0.0, 1e-9);
    (cross ? across : over) += 1;
  }
  EXPECT_GT(over, 150);
  EXPECT_GT(across, 150);
}

// A point (a == b) outside, on an edge's and a vertex's Voronoi region, and inside.
GTEST_TEST(SegmentToPolyhedronTest, PointQueriesFindFaceEdgeAndVertex) {
  auto box = ConvexPolyhedron::MakeBox({0.2, 0.2, 0.2}, Pose::Identity());
  ASSERT_TRUE(box.ok());
  const Eigen::Vector3d face(0.0, 0.0, 0.13), edge(0.13, 0.0, 0.14), vertex(0.12, 0.12, 0.12);
  EXPECT_NEAR(SegmentToPolyhedron(face, face, *box, 1.0)->distance, 0.03, 1e-12);
  EXPECT_NEAR(SegmentToPolyhedron(edge, edge, *box, 1.0)->distance, std::hypot(0.03, 0.04), 1e-12);
  EXPECT_NEAR(SegmentToPolyhedron(vertex, vertex, *box, 1.0)->distance, std::sqrt(3 * 0.02 * 0.02), 1e-12);
  EXPECT_FALSE(SegmentToPolyhedron(face, face, *box, 0.029).has_value());
  const Eigen::Vector3d inside(0.0, 0.0, 0.09);
  auto in = SegmentToPolyhedron(inside, inside, *box, 0.01);
  ASSERT_TRUE(in.has_value());
  EXPECT_TRUE(in->penetrating);
  EXPECT_NEAR(in->distance, -0.01, 1e-12);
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

// Bit for bit what the segment query gives for a segment of length zero, on every branch: far
// (box and plane rejections), inside (penetrating), over a face, nearest to an edge or a
// vertex, on boxes, small hulls and many-faced hulls (GJK first), with signed zeros.
void ExpectSameAsDegenerateSegment(const Eigen::Vector3d& p, const ConvexPolyhedron& poly, double max_distance,
                                   NarrowPhase mode, int* found) {
  const auto seg = SegmentToPolyhedron(p, p, poly, max_distance, mode);
  const auto pt = PointToPolyhedron(p, poly, max_distance, mode);
  ASSERT_EQ(seg.has_value(), pt.has_value()) << p.transpose();
  if (!seg) return;
  ++*found;
  auto bits = [](double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  EXPECT_EQ(bits(seg->distance), bits(pt->distance)) << p.transpose();
  EXPECT_EQ(bits(seg->t), bits(pt->t));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(bits(seg->p_WX[i]), bits(pt->p_WX[i])) << p.transpose();
    EXPECT_EQ(bits(seg->p_WY[i]), bits(pt->p_WY[i])) << p.transpose();
  }
  EXPECT_EQ(seg->penetrating, pt->penetrating);
  EXPECT_EQ(seg->fcl_failed, pt->fcl_failed);
}

GTEST_TEST(PointToPolyhedronTest, IsTheDegenerateSegmentQueryBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int found = 0, penetrating = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Matrix3d R = RandomRotation(rng, u);
    const Pose X = MakePose({0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)}, trial % 4 == 0 ? Eigen::Matrix3d::Identity() : R);
    std::vector<Eigen::Vector3d> points;
    for (int k = 0; trial % 3 != 0 && k < (trial % 3 == 1 ? 6 : 40); ++k) {
      const Eigen::Vector3d d = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      points.push_back(X * Eigen::Vector3d(0.15 * d.x(), 0.1 * d.y(), 0.2 * d.z()));
    }
    Result<ConvexPolyhedron> poly = points.empty() ? ConvexPolyhedron::MakeBox({0.15, 0.10, 0.25}, X)
                                                   : ConvexPolyhedron::MakeFromVertices(points);
    ASSERT_TRUE(poly.ok());
    for (int k = 0; k < 200; ++k) {
      Eigen::Vector3d p = X.translation() + 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      if (k % 10 == 0) p = poly->vertices()[k % poly->vertices().size()] + 1e-3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      if (k % 10 == 1) p = -0.0 * p;  // (-0, -0, -0) or mixed signed zeros
      if (k % 10 == 2) p.x() = -0.0;
      penetrating += poly->SignedPlaneDistance(p) < 0;
      for (const NarrowPhase mode : {NarrowPhase::kAuto, NarrowPhase::kGjk}) {
        for (const double limit : {0.002, 0.05, 10.0}) ExpectSameAsDegenerateSegment(p, *poly, limit, mode, &found);
      }
    }
  }
  EXPECT_GT(found, 20000);
  EXPECT_GT(penetrating, 1000);
  EXPECT_THROW(PointToPolyhedron({NAN, 0, 0}, ConvexPolyhedron::MakeBox({0.1, 0.1, 0.1}, Pose::Identity()).value(), 1.0),
               std::exception);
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
