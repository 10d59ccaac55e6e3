// The stiffness a station renders locally over a slow link (dlo::HeldStiffness): the beam
// formula on a straight cable, the rules it picks contacts by, and the simulated cable it
// stands for.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "common/dlo/dlo.h"
#include "tests/utilities/scenes.h"

namespace virep::dlo {
namespace {

using Eigen::Vector3d;

// 0.3 m, r = 3 mm, E = 6 GPa, 30 segments, gripped at V1, lying straight along x.
struct Straight {
  explicit Straight(ElasticOptions o = {})
      : spec(testing::ElasticCable(0.3, 0.003, 6e9, 30)),
        model(DloModel::FromSpec(spec, o).value()),
        state(MakeInitialState(model, geometry::MakePose({0.3, 0, 0.1}))) {}
  // A contact pushing along +z at arc position edge + s.
  void Push(int edge, double s, double lambda = 1e-6) {
    SimContact c;
    c.edge = edge;
    c.s = s;
    c.n_W = Vector3d::UnitZ();
    c.lambda_n = lambda;
    state.contacts.push_back(c);
  }
  double EI() const { return 6e9 * M_PI * std::pow(0.003, 4) / 4; }
  double EA() const { return 6e9 * M_PI * 0.003 * 0.003; }
  // The contact's spring: contact_stiffness times the length the contact stands for.
  double ContactCompliance(bool end) const {
    return 1.0 / (model.options().contact_stiffness * (end ? 0.5 : 1.0) * model.segment_length());
  }
  world::DloSpec spec;
  DloModel model;
  DloState state;
};

// The stiffness of a chain of compliances added in series (m/N).
double Stiffness(double compliance) { return 1.0 / compliance; }

// Pressed down at the grasp with its far end on a face: a pinned-guided beam, 3 E I / L^3, in
// series with the contact's spring, the gripper's rotational coupling (the lever L) and the
// coupling; along the cable it is the stretch L / (E A) instead, and the lever is zero.
GTEST_TEST(HeldStiffnessTest, AStraightCableOnItsFarEndIsAPinnedBeamInSeriesWithTheCoupling) {
  Straight c;
  c.Push(0, 0.0);
  const ElasticOptions& o = c.model.options();
  ASSERT_EQ(c.model.grasp_node(), 30);
  const double L = 0.3;
  const double across = 1 / o.coupling_stiffness + L * L * L / (3 * c.EI()) + c.ContactCompliance(true) +
                        L * L / o.coupling_rot_stiffness;
  EXPECT_NEAR(HeldStiffness(c.model, c.state, Vector3d::UnitZ()), Stiffness(across), 1e-9 * Stiffness(across));
  const double along = 1 / o.coupling_stiffness + L / c.EA() + c.ContactCompliance(true);
  EXPECT_NEAR(HeldStiffness(c.model, c.state, Vector3d::UnitX()), Stiffness(along), 1e-9 * Stiffness(along));
  // Without the rotational coupling (a 3-DOF device: the orientation follows the device).
  ElasticOptions kinematic_turn;
  kinematic_turn.coupling_rotation = false;
  Straight k(kinematic_turn);
  k.Push(0, 0.0);
  const double clamped = 1 / o.coupling_stiffness + L * L * L / (3 * k.EI()) + k.ContactCompliance(true);
  EXPECT_NEAR(HeldStiffness(k.model, k.state, Vector3d::UnitZ()), Stiffness(clamped), 1e-9 * Stiffness(clamped));
}

// Only the nearest pushing contact on a side counts (the cable beyond it carries nothing of a
// push at the grasp), between nodes included; a contact that does not push counts for nothing.
GTEST_TEST(HeldStiffnessTest, TheNearestPushingContactOfASideCounts) {
  ElasticOptions o;
  o.coupling_rotation = false;
  Straight near(o);
  near.Push(0, 0.0);
  near.Push(14, 0.5);
  near.Push(20, 0.0, 0.0);  // nearer, but not pushing
  const double L = (30 - 14.5) * near.model.segment_length();
  const double c = 1 / o.coupling_stiffness + L * L * L / (3 * near.EI()) + near.ContactCompliance(false);
  EXPECT_NEAR(HeldStiffness(near.model, near.state, Vector3d::UnitZ()), Stiffness(c), 1e-9 * Stiffness(c));
  // The same contacts in the other order.
  Straight swapped(o);
  swapped.Push(14, 0.5);
  swapped.Push(0, 0.0);
  EXPECT_DOUBLE_EQ(HeldStiffness(swapped.model, swapped.state, Vector3d::UnitZ()),
                   HeldStiffness(near.model, near.state, Vector3d::UnitZ()));
  // A contact at the grasp itself: its spring and the coupling only.
  Straight at(o);
  at.Push(29, 1.0);
  const double c_at = 1 / o.coupling_stiffness + at.ContactCompliance(true);
  EXPECT_NEAR(HeldStiffness(at.model, at.state, Vector3d::UnitZ()), Stiffness(c_at), 1e-9 * Stiffness(c_at));
}

// Bent at a right angle (a = 0.15 m along x from the contact, then b = 0.15 m along y to the
// grasp) and pushed along z: the first leg bends (a^3 / 3 E I), the second bends (b^3 / 3 E I)
// and twists under the lever a (a^2 b / G J); the gripper's lever is the chord, a^2 + b^2.
GTEST_TEST(HeldStiffnessTest, ABentCableAlsoTwists) {
  Straight c;
  const double l = c.model.segment_length(), a = 15 * l, b = 15 * l;
  for (int i = 0; i <= 30; ++i) c.state.p_WN[i] = i <= 15 ? Vector3d(i * l, 0, 0.1) : Vector3d(a, (i - 15) * l, 0.1);
  c.Push(0, 0.0);
  const ElasticOptions& o = c.model.options();
  const double GJ = c.model.shear_modulus() * M_PI * std::pow(0.003, 4) / 2;
  const double want = 1 / o.coupling_stiffness + (a * a * a + b * b * b) / (3 * c.EI()) + a * a * b / GJ +
                      c.ContactCompliance(true) + (a * a + b * b) / o.coupling_rot_stiffness;
  EXPECT_NEAR(HeldStiffness(c.model, c.state, Vector3d::UnitZ()), Stiffness(want), 1e-9 * Stiffness(want));
}

GTEST_TEST(HeldStiffnessTest, NothingPushingOrABadAxisIsZero) {
  Straight c;
  EXPECT_EQ(HeldStiffness(c.model, c.state, Vector3d::UnitZ()), 0.0);
  c.Push(0, 0.0, 0.0);
  EXPECT_EQ(HeldStiffness(c.model, c.state, Vector3d::UnitZ()), 0.0);
  c.Push(0, 0.0);
  EXPECT_GT(HeldStiffness(c.model, c.state, Vector3d::UnitZ()), 0.0);
  EXPECT_EQ(HeldStiffness(c.model, c.state, Vector3d(0, 0, 2)), 0.0);
  EXPECT_EQ(HeldStiffness(c.model, c.state, Vector3d(0, 0, NAN)), 0.0);
}

// The simulated cable: held level with its far end resting on a narrow block, the device
// lowered by 1 mm. The force change over the displacement (averaged over the last 0.5 s of
// each rest, against the cable's small oscillation) is what HeldStiffness says, within 5 %,
// with the gripper's orientation coupled (2 N m/rad: the cable turns the gripper) and following
// the device. The coupling's 800 N/m that the station was sent before is 20-60x off.
double SimulatedStiffness(const ElasticOptions& o, double* formula) {
  const world::DloSpec spec = testing::ElasticCable(0.3, 0.003, 6e9, 30);
  const DloModel m = DloModel::FromSpec(spec, o).value();
  // Gripper (V1) at x = 0.3, the free end V0 at x = 0 over a block whose top is at z = 0.05.
  const world::Scene scene =
      world::Scene::Make("tip", {0, 0, -9.81}, {testing::Box(7, {0.05, 0.1, 0.1}, {-0.02, 0, 0})}, spec).value();
  const auto at = [](double z) { return geometry::MakePose({0.3, 0, z}); };
  const double z_rest = 0.05 + spec.radius;
  DloState s = MakeInitialState(m, at(z_rest + 0.01));
  double z = z_rest + 0.01;
  for (int i = 0; i < 500; ++i) Step(m, StepInput{at(z), true, 1e-3, &scene}, &s);  // Sag.
  const auto pushing = [&] {
    for (const auto& c : s.contacts) {
      if (c.lambda_n > 0) return true;
    }
    return false;
  };
  for (int i = 0; i < 20000 && !pushing(); ++i) Step(m, StepInput{at(z -= 1e-6), true, 1e-3, &scene}, &s);
  EXPECT_TRUE(pushing());
  const auto settle_and_measure = [&](double z_target) {
    const double z0 = z;
    for (int i = 0; i < 500; ++i) Step(m, StepInput{at(z0 + (z_target - z0) * (i + 1) / 500.0), true, 1e-3, &scene}, &s);
    z = z_target;
    for (int i = 0; i < 1500; ++i) Step(m, StepInput{at(z), true, 1e-3, &scene}, &s);
    double sum = 0;
    for (int i = 0; i < 500; ++i) sum += Step(m, StepInput{at(z), true, 1e-3, &scene}, &s).device.force.z();
    return sum / 500;
  };
  const double f0 = settle_and_measure(z - 1e-3);  // a preload
  const double f1 = settle_and_measure(z - 1e-3);
  *formula = HeldStiffness(m, s, Vector3d::UnitZ());
  return (f1 - f0) / 1e-3;
}

GTEST_TEST(HeldStiffnessTest, IsTheSimulatedCablesStiffness) {
  for (const bool rotation : {true, false}) {
    ElasticOptions o;
    o.coupling_rotation = rotation;
    double formula = 0;
    const double simulated = SimulatedStiffness(o, &formula);
    std::printf("orientation %s: simulated %.2f N/m, HeldStiffness %.2f N/m, the coupling %.0f N/m\n",
                rotation ? "coupled" : "following the device", simulated, formula, o.coupling_stiffness);
    EXPECT_NEAR(formula, simulated, 0.05 * simulated);
  }
}

}  // namespace
}  // namespace virep::dlo
