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


// Label hysteresis (contact-states.md §6.5, mu = 2 deg): a segment across the cube's top/+x
// edge, its contact normal leaning alpha from the top face's normal towards the side. Without
// history the face snaps up to theta_n = 10 deg; a contact that was on the face stays there
// up to theta_n + 2 mu = 14 deg, one that was on the edge stays there down to theta_n - mu =
// 8 deg. Slightly off the surface (0.3 mm) the normal is the true direction, not a face's.
std::vector<Vector3d> AcrossTheEdge(double alpha_deg, double gap = 0.0) {
  const Vector3d n(std::sin(Deg(alpha_deg)), 0, std::cos(Deg(alpha_deg)));
  const Vector3d u(std::cos(Deg(alpha_deg)), 0, -std::sin(Deg(alpha_deg)));
  return Centred(kEdge + (kR + gap) * n, u);
}

std::string AfterHistory(const world::Scene& scene, const std::vector<std::vector<Vector3d>>& frames) {
  const dlo::DloModel model = dlo::DloModel::FromSpec(scene.dlo()).value();
  ContactSelector selector(scene, model, ContactParams{});
  std::string last;
  for (const auto& f : frames) last = selector.Update(f).ToString();
  return last;
}

GTEST_TEST(ClassifyTest, FaceEdgeLabelHysteresis) {
  const world::Scene cube = Cube();
  EXPECT_EQ(StateOf(cube, AcrossTheEdge(5)), "E/F,7");
  EXPECT_EQ(StateOf(cube, AcrossTheEdge(9)), "E/F,7");
  EXPECT_EQ(StateOf(cube, AcrossTheEdge(12)), "E/E-2,7");
  EXPECT_EQ(StateOf(cube, AcrossTheEdge(30)), "E/E-2,7");
  EXPECT_EQ(AfterHistory(cube, {AcrossTheEdge(5), AcrossTheEdge(12)}), "E/F,7");    // kept up to 14
  EXPECT_EQ(AfterHistory(cube, {AcrossTheEdge(5), AcrossTheEdge(16)}), "E/E-2,7");  // left beyond
  EXPECT_EQ(AfterHistory(cube, {AcrossTheEdge(30), AcrossTheEdge(9)}), "E/E-2,7");  // kept down to 8
  EXPECT_EQ(AfterHistory(cube, {AcrossTheEdge(30), AcrossTheEdge(6)}), "E/F,7");    // left below
  // 0.3 mm off the surface, inside delta_on, or overlapping it by 1.5 mm (the axis 0.5 mm from
  // the edge): the normal is the direction from the edge to the axis, 30 deg, an edge contact.
  EXPECT_EQ(StateOf(cube, AcrossTheEdge(30, 0.0003)), "E/E-2,7");
  EXPECT_EQ(StateOf(cube, AcrossTheEdge(30, -0.0015)), "E/E-2,7");
}

// E/E-1 (lined up with the edge, theta_par = 5 deg) against E/E-2, with its hysteresis: an
// E/E-1 stays up to theta_par + mu = 7 deg, an E/E-2 becomes E/E-1 only below theta_par -
// 2 mu = 1 deg.
std::vector<Vector3d> AlongTheEdge(double beta_deg) {
  const Vector3d u = std::cos(Deg(beta_deg)) * Vector3d(0, 1, 0) + std::sin(Deg(beta_deg)) * kW;
  return Centred(Vector3d(0.05, 0.0, 0.05) + kR * kBisector, u);
}

GTEST_TEST(ClassifyTest, EdgeEdgeAlignmentHysteresis) {
  const world::Scene cube = Cube();
  EXPECT_EQ(StateOf(cube, AlongTheEdge(3)), "E/E-1,7");
  EXPECT_EQ(StateOf(cube, AlongTheEdge(6)), "E/E-2,7");
  EXPECT_EQ(AfterHistory(cube, {AlongTheEdge(0), AlongTheEdge(6)}), "E/E-1,7");
  EXPECT_EQ(AfterHistory(cube, {AlongTheEdge(0), AlongTheEdge(8)}), "E/E-2,7");
  EXPECT_EQ(AfterHistory(cube, {AlongTheEdge(30), AlongTheEdge(3)}), "E/E-2,7");
  EXPECT_EQ(AfterHistory(cube, {AlongTheEdge(30), AlongTheEdge(0.5)}), "E/E-1,7");
}

// A gripped end is no free tip: pushed into the face end-on it is a body contact (E/F), at
// either end of the cable; the free end so pushed is V/F. The E/F line flag says whether the
// segment lies along the face (within theta_n).
GTEST_TEST(ClassifyTest, OnlyAFreeEndIsATipAndTheLineFlagFollowsTheSegment) {
  const Vector3d down_tilted(std::cos(Deg(30)), 0, std::sin(Deg(30)));
  const Vector3d end(0, 0, 0.05 + kR);
  world::DloSpec at_v0 = Cube().dlo();
  at_v0.grasp = 0.0;
  const world::Scene gripped_v0 = world::Scene::Make("g0", Cube().gravity(), Cube().objects(), at_v0).value();
  EXPECT_EQ(StateOf(Cube(), Rlo(end, down_tilted)), "V/F,7");          // V0 free (V1 gripped)
  EXPECT_EQ(StateOf(gripped_v0, Rlo(end, down_tilted)), "E/F,7");     // V0 gripped
  EXPECT_EQ(StateOf(gripped_v0, {end + kL * down_tilted, end}), "V/F,7");  // V1 free
  EXPECT_EQ(StateOf(Cube(), {end + kL * down_tilted, end}), "E/F,7");      // V1 gripped
  const world::Scene cube3 = Cube(3);  // The selector references its scene.
  const dlo::DloModel model = dlo::DloModel::FromSpec(cube3.dlo()).value();
  auto line_of = [&](const std::vector<Vector3d>& p) {
    ContactSelector selector(cube3, model, ContactParams{});
    const ContactState& st = selector.Update(p);
    EXPECT_EQ(st.ToString(), "E/F,7");
    return !st.contacts.empty() && st.contacts[0].line;
  };
  const double h = 0.05 + kR, l = kL / 3;
  EXPECT_TRUE(line_of({{-1.5 * l, 0, h}, {-0.5 * l, 0, h}, {0.5 * l, 0, h}, {1.5 * l, 0, h}}));
  // A V whose middle segment lies flat, its outer ones rising 40 deg: the body touches along
  // the middle segment (line); raised 20 deg at the middle node instead: no line.
  const double up = std::tan(Deg(20)) * l;
  EXPECT_FALSE(line_of({{-1.5 * l, 0, h + up + 0.02}, {-0.5 * l, 0, h + up}, {0.5 * l, 0, h}, {1.5 * l, 0, h + up}}));
}

}  // namespace
}  // namespace virep::contact
