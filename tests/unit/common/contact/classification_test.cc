// The canonical classification cases of contact-states.md §6.5 (r = 2 mm, delta_on = 0.5 mm,
// theta_n = 10 deg, theta_par = 5 deg; 100 mm cube, id 7), each checked in the cube's own frame
// and in a rotated, off-origin copy of the whole scene, plus the tolerance boundaries.
#include "common/contact/classification.h"

#include <gtest/gtest.h>

#include "common/contact/selection.h"
#include "tests/utilities/scenes.h"

namespace virep::contact {
namespace {

using Eigen::Vector3d;
using testing::Box;

constexpr double kR = 0.002;
constexpr double kL = 0.06;
const Vector3d kEdge(0.05, 0.0, 0.05);  // A point on the top/+x edge of the cube.
const Vector3d kCorner(0.05, 0.05, 0.05);
const Vector3d kBisector = Vector3d(1, 0, 1).normalized();
const Vector3d kW = Vector3d(1, 0, -1).normalized();  // Normal to the edge and the bisector.

double Deg(double d) { return d * M_PI / 180.0; }

world::Scene Cube(int segments = 1) {
  return testing::MakeScene({Box(7, {0.1, 0.1, 0.1}, Vector3d::Zero())}, kL, kR, segments);
}

// State of a polyline against a scene, with no history.
std::string StateOf(const world::Scene& scene, const std::vector<Vector3d>& p_WN) {
  const dlo::DloModel model = dlo::DloModel::FromSpec(scene.dlo()).value();
  ContactSelector selector(scene, model, ContactParams{});
  return selector.Update(p_WN).ToString();
}

// Runs a case in the scene frame and in a rotated, translated copy.
void ExpectState(const world::Scene& scene, const std::vector<Vector3d>& p_WN,
                 const std::string& expected) {
  EXPECT_EQ(StateOf(scene, p_WN), expected) << "in the scene frame";
  const geometry::Pose X_AW = testing::ArbitraryPose_AW();
  std::vector<Vector3d> moved;
  for (const auto& p : p_WN) moved.push_back(X_AW * p);
  EXPECT_EQ(StateOf(scene.Transformed(X_AW), moved), expected) << "in the moved copy";
}

// Straight RLO from the free tip V0 along u (V1 is gripped).
std::vector<Vector3d> Rlo(const Vector3d& tip, const Vector3d& u) { return {tip, tip + kL * u.normalized()}; }
std::vector<Vector3d> Centred(const Vector3d& c, const Vector3d& u) {
  return {c - 0.5 * kL * u.normalized(), c + 0.5 * kL * u.normalized()};
}

GTEST_TEST(ClassifyTest, TipOnFaceTiltedIsVertexFace) {
  for (double tilt : {30.0, 15.0, 11.0}) {
    SCOPED_TRACE(tilt);
    ExpectState(Cube(), Rlo({0, 0, 0.05 + kR}, {std::cos(Deg(tilt)), 0, std::sin(Deg(tilt))}), "V/F,7");
  }
}

GTEST_TEST(ClassifyTest, TipOnFaceNearlyFlatIsEdgeFace) {
  for (double tilt : {5.0, 9.0}) {
    SCOPED_TRACE(tilt);
    ExpectState(Cube(), Rlo({0, 0, 0.05 + kR}, {std::cos(Deg(tilt)), 0, std::sin(Deg(tilt))}), "E/F,7");
  }
}

GTEST_TEST(ClassifyTest, FlatOnFaceAndNearItsEdgeIsEdgeFace) {
  ExpectState(Cube(), Rlo({-0.03, 0, 0.05 + kR}, {1, 0, 0}), "E/F,7");       // flat
  ExpectState(Cube(), Rlo({0.02, 0, 0.05 + kR}, {1, 0, 0}), "E/F,7");        // flat over an edge
  ExpectState(Cube(), Rlo({0.0498, -0.03, 0.05 + kR}, {0, 1, 0}), "E/F,7");  // 0.2 mm inside
  ExpectState(Cube(), Rlo({0.0502, -0.03, 0.05 + kR}, {0, 1, 0}), "E/F,7");  // 0.2 mm outside
}

GTEST_TEST(ClassifyTest, AlongAnEdgeIsUnstableEdgeEdge1) {
  ExpectState(Cube(), Rlo(Vector3d(0.05, -0.03, 0.05) + kR * kBisector, {0, 1, 0}), "E/E-1,7");
}

GTEST_TEST(ClassifyTest, AcrossAnEdgeIsEdgeEdge2UnlessNearlyAligned) {
  const Vector3d c = kEdge + kR * kBisector;
  const Vector3d e(0, 1, 0);
  ExpectState(Cube(), Centred(c, kW), "E/E-2,7");  // 90 degrees
  ExpectState(Cube(), Centred(c, std::cos(Deg(20)) * e + std::sin(Deg(20)) * kW), "E/E-2,7");
  ExpectState(Cube(), Centred(c, std::cos(Deg(7)) * e + std::sin(Deg(7)) * kW), "E/E-2,7");
  ExpectState(Cube(), Centred(c, std::cos(Deg(3)) * e + std::sin(Deg(3)) * kW), "E/E-1,7");
}

GTEST_TEST(ClassifyTest, TipOnEdgeAndOnVertex) {
  ExpectState(Cube(), Rlo(kEdge + kR * kBisector, kBisector), "V/E,7");
  const Vector3d d = Vector3d(1, 1, 1).normalized();
  ExpectState(Cube(), Rlo(kCorner + kR * d, d), "V/V,7");
}

GTEST_TEST(ClassifyTest, BodyOverACornerIsEdgeVertex) {
  const Vector3d d = Vector3d(1, 1, 1).normalized();
  ExpectState(Cube(), Centred(kCorner + kR * d, Vector3d(1, -1, 0)), "E/V,7");
}

GTEST_TEST(ClassifyTest, PolylineHangingOverAnEdgeIsOneEdgeFace) {
  const Vector3d n1(0.051, 0, 0.05 + kR);
  ExpectState(Cube(2), {{-0.01, 0, 0.05 + kR}, n1, n1 + 0.03 * Vector3d(1, 0, -1).normalized()}, "E/F,7");
}

GTEST_TEST(ClassifyTest, PolylineDrapedOnTwoFacesIsTwoEdgeFaces) {
  ExpectState(Cube(2), {{-0.02, 0, 0.05 + kR}, {0.05 + kR, 0, 0.05 + kR}, {0.05 + kR, 0, 0.0}},
              "E/F,7 & E/F,7");
}

GTEST_TEST(ClassifyTest, AwayFromEverythingIsN) {
  ExpectState(Cube(), Rlo({0.2, 0.2, 0.2}, {1, 0, 0}), "N");
}

GTEST_TEST(ClassifyTest, TipOnWallBodyOnBlock) {
  const world::Scene scene = testing::MakeScene(
      {Box(1, {0.01, 0.1, 0.1}, {-0.005, 0, 0.05}), Box(2, {0.1, 0.1, 0.05}, {0.05, 0, 0.025})}, kL, kR);
  ExpectState(scene, Rlo({kR, 0, 0.05 + kR}, {1, 0, 0}), "V/F,1 & E/F,2");
}

// delta_on = 0.5 mm: a new contact at a 0.45 mm gap, none at 0.55 mm.
GTEST_TEST(ClassifyTest, GapToleranceBoundary) {
  ExpectState(Cube(), Rlo({-0.03, 0, 0.05 + kR + 0.00045}, {1, 0, 0}), "E/F,7");
  ExpectState(Cube(), Rlo({-0.03, 0, 0.05 + kR + 0.00055}, {1, 0, 0}), "N");
}

// Composed object: a horizontal bar (6) on two posts (4, 5), as the top of a hole. In the upper
// corner of the hole the RLO touches the bar and the post: two face contacts, never the
// paper's unstable E/E-1 on the post's top edge (whose top face is covered by the bar), even
// when pressed slightly into both parts.
GTEST_TEST(ClassifyTest, ComposedObjectCornerGivesFaceContactsOnly) {
  const world::Scene scene = testing::MakeScene(
      {Box(4, {0.01, 0.12, 0.06}, {0.155, -0.09, 0.07}, "hole"),
       Box(5, {0.01, 0.12, 0.06}, {0.155, 0.09, 0.07}, "hole"),
       Box(6, {0.01, 0.30, 0.10}, {0.155, 0.0, 0.15}, "hole")},
      0.2, 0.004);
  for (double press : {0.0, 0.0003, 0.0008}) {
    SCOPED_TRACE(press);
    const Vector3d tip(0.12, 0.03 - 0.004 + press, 0.10 - 0.004 + press);
    ExpectState(scene, Rlo(tip, {1, 0, 0}), "E/F,5 & E/F,6");
  }
}

// A DLO lying across the seam of two coplanar parts touches both, never the seam edge, also
// when its contact normal at the seam leans towards the covered face.
GTEST_TEST(ClassifyTest, SeamOfCoplanarPartsGivesTwoFaceContacts) {
  const world::Scene scene = testing::MakeScene(
      {Box(3, {0.01, 0.3, 0.04}, {0.005, 0, 0.02}, "plate"),
       Box(4, {0.01, 0.3, 0.06}, {0.005, 0, 0.07}, "plate")},
      0.06, kR);
  ExpectState(scene, Rlo({0.01 + kR, 0, 0.02}, {0, 0, 1}), "E/F,3 & E/F,4");
  // Along the seam line itself, leaning 30 degrees over the covered top face of part 3.
  const Vector3d lean(std::cos(Deg(30)), 0, std::sin(Deg(30)));
  ExpectState(scene, Rlo(Vector3d(0.01, -0.03, 0.04) + kR * lean, {0, 1, 0}), "E/F,3 & E/F,4");
  // Without the group the same configuration is an edge contact on part 3.
  const world::Scene loose = testing::MakeScene(
      {Box(3, {0.01, 0.3, 0.04}, {0.005, 0, 0.02}), Box(4, {0.01, 0.3, 0.06}, {0.005, 0, 0.07})},
      0.06, kR);
  EXPECT_EQ(StateOf(loose, Rlo(Vector3d(0.01, -0.03, 0.04) + kR * lean, {0, 1, 0})),
            "E/E-1,3 & E/F,4");
}

}  // namespace
}  // namespace virep::contact
