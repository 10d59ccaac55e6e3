#include "common/dlo/dlo.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/utilities/compare.h"
#include "tests/utilities/scenes.h"

namespace virep::dlo {
namespace {

using testing::CompareVectors;

// The paper prototype's RLO ("proxy": false) lies along the gripper's +x axis with the gripper at
// arc length `grasp` and is a kinematic copy of the device pose.
GTEST_TEST(DloTest, KinematicRloFollowsTheGripperAtTheGraspPoint) {
  world::DloSpec spec;
  spec.length = 0.2;
  spec.radius = 0.004;
  spec.grasp = 0.15;
  spec.segments = 2;
  spec.proxy = false;
  Result<DloModel> model = DloModel::FromSpec(spec);
  ASSERT_TRUE(model.ok());
  EXPECT_EQ(model->num_nodes(), 3);
  const geometry::Pose X_WG = testing::ArbitraryPose_AW();
  DloState state = MakeInitialState(*model, X_WG);
  EXPECT_TRUE(CompareVectors(state.p_WN[0], X_WG * Eigen::Vector3d(-0.15, 0, 0), 1e-12));
  EXPECT_TRUE(CompareVectors(state.p_WN[2], X_WG * Eigen::Vector3d(0.05, 0, 0), 1e-12));

  // Moving the device moves the RLO rigidly while gripped ...
  geometry::Pose X_WD = X_WG;
  X_WD.translation() += Eigen::Vector3d(0.01, 0.02, 0.03);
  Step(*model, StepInput{X_WD, true, 1e-3, &testing::EmptyScene()}, &state);
  EXPECT_TRUE(CompareVectors(state.p_WN[1], X_WD * Eigen::Vector3d(-0.05, 0, 0), 1e-12));
  EXPECT_NEAR(state.time, 1e-3, 1e-15);
  // ... and not at all once released.
  const auto before = state.p_WN;
  X_WD.translation() += Eigen::Vector3d(0.1, 0, 0);
  Step(*model, StepInput{X_WD, false, 1e-3, &testing::EmptyScene()}, &state);
  EXPECT_TRUE(CompareVectors(state.p_WN[0], before[0], 0.0));
  EXPECT_FALSE(state.gripped);
}

// The default rigid RLO is a 6-DOF proxy body: coupled to the device, it settles at the device
// pose less the sag of its weight on the coupling springs (W / K down, and a tilt of
// W * lever / K_r), and falls freely when released (no invented drag: within 0.5 % of g t^2 / 2
// after 0.4 s; the symplectic step itself is 1 / n = 0.25 % long).
GTEST_TEST(DloTest, ProxyRloFollowsTheDeviceAndFallsWhenReleased) {
  world::DloSpec spec;
  spec.length = 0.2;
  spec.radius = 0.004;
  spec.grasp = 0.15;
  spec.segments = 4;  // the gripper holds the node nearest to the grasp: here exactly at 0.15
  Result<DloModel> model = DloModel::FromSpec(spec);
  ASSERT_TRUE(model.ok());
  ASSERT_TRUE(model->simulated());
  ASSERT_EQ(model->grasp_node(), 3);
  const geometry::Pose X_WG = geometry::MakePose({0.3, -0.1, 0.2});
  DloState state = MakeInitialState(*model, X_WG);
  geometry::Pose X_WD = X_WG;
  X_WD.translation() += Eigen::Vector3d(0.01, 0.02, 0.03);
  for (int i = 0; i < 1000; ++i) Step(*model, StepInput{X_WD, true, 1e-3, &testing::EmptyScene()}, &state);
  const ElasticOptions o;
  const double W = model->mass() * 9.81;
  EXPECT_NEAR((state.p_WN[4] - state.p_WN[0]).norm(), 0.2, 1e-6);  // rigid
  EXPECT_NEAR(state.X_WG.translation().z(), X_WD.translation().z() - W / o.coupling_stiffness, 2e-5);
  EXPECT_NEAR(state.X_WG.translation().x(), X_WD.translation().x(), 1e-5);
  const double tilt = W * (0.15 - 0.1) / o.coupling_rot_stiffness;  // rad, V0 end lower
  EXPECT_NEAR(state.p_WN[4].z() - state.p_WN[0].z(), 0.2 * std::sin(tilt), 0.1 * 0.2 * tilt);
  const double z0 = state.X_WG.translation().z();
  for (int i = 0; i < 400; ++i) Step(*model, StepInput{X_WD, false, 1e-3, &testing::EmptyScene()}, &state);
  const double t = 0.4, drop = 9.81 * t * t / 2;
  EXPECT_NEAR(z0 - state.X_WG.translation().z(), drop, 0.005 * drop);
}

GTEST_TEST(DloTest, RejectsBadInputAndUnsupportedModels) {
  world::DloSpec spec;
  spec.proxy = false;
  Result<DloModel> model = DloModel::FromSpec(spec);
  ASSERT_TRUE(model.ok());
  DloState state = MakeInitialState(*model, geometry::Pose::Identity());
  geometry::Pose nan_pose = geometry::Pose::Identity();
  nan_pose.translation().x() = NAN;
  // One policy for every model: a non-finite pose is held at the last good one and flagged.
  const auto before = state.p_WN;
  EXPECT_TRUE(Step(*model, StepInput{nan_pose, true, 1e-3, &testing::EmptyScene()}, &state).input_rejected);
  EXPECT_EQ(state.p_WN, before);
  EXPECT_THROW(Step(*model, StepInput{geometry::Pose::Identity(), true, 0.0, &testing::EmptyScene()}, &state), std::exception);
  EXPECT_THROW(Step(*model, StepInput{geometry::Pose::Identity(), true, 1e-3, nullptr}, &state), std::exception);
  // The simulated proxy does the same.
  spec.proxy.reset();
  const DloModel proxy = DloModel::FromSpec(spec).value();
  DloState ps = MakeInitialState(proxy, geometry::Pose::Identity());
  EXPECT_TRUE(Step(proxy, StepInput{nan_pose, true, 1e-3, &testing::EmptyScene()}, &ps).input_rejected);
  for (const auto& p : ps.p_WN) EXPECT_TRUE(p.allFinite());
  spec.model = "elastic";
  spec.segments = 1;
  EXPECT_FALSE(DloModel::FromSpec(spec).ok());  // An elastic rod needs >= 2 segments.
  spec.segments = 10;
  ElasticOptions bad;
  bad.substeps = 0;
  EXPECT_FALSE(DloModel::FromSpec(spec, bad).ok());
  bad = ElasticOptions{};
  bad.pinned_nodes = {99};
  EXPECT_FALSE(DloModel::FromSpec(spec, bad).ok());
  EXPECT_TRUE(DloModel::FromSpec(spec).ok());
}

// FromSpec validates everything its header promises, whatever the caller built by hand.
GTEST_TEST(DloTest, FromSpecRefusesUnusableSpecs) {
  const auto refused = [](auto edit, const char* field) {
    world::DloSpec spec;
    edit(spec);
    const Result<DloModel> m = DloModel::FromSpec(spec);
    ASSERT_FALSE(m.ok()) << field;
    EXPECT_EQ(m.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(m.status().message().find(field), std::string::npos) << m.status().message();
  };
  refused([](world::DloSpec& s) { s.grasp = s.length + 0.01; }, "grasp");
  refused([](world::DloSpec& s) { s.grasp = -0.01; }, "grasp");
  refused([](world::DloSpec& s) { s.radius = 0; }, "radius");
  refused([](world::DloSpec& s) { s.model = "rigd"; }, "model");
  refused([](world::DloSpec& s) { s.length = NAN; }, "length");
  refused([](world::DloSpec& s) { s.density = -1; }, "density");
  refused([](world::DloSpec& s) { s.segments = 0; }, "segments");
  refused([](world::DloSpec& s) { s.solver = "newton"; }, "solver");
  refused([](world::DloSpec& s) { s.poisson = 0.5; }, "poisson");
  world::DloSpec ok;
  ok.grasp = ok.length;  // The far end is a valid grasp.
  EXPECT_TRUE(DloModel::FromSpec(ok).ok());
}

// The kinematic RLO's clamp wrench is its weight, with the moment about the gripper point (not
// the world origin): a rod gripped at V1 pointing along +x, far from the origin.
GTEST_TEST(DloTest, KinematicClampTorqueIsAboutTheGripper) {
  world::DloSpec spec;
  spec.proxy = false;
  spec.length = 0.2;
  spec.grasp = 0.2;
  const DloModel model = DloModel::FromSpec(spec).value();
  const geometry::Pose X_WG = geometry::MakePose({3.0, -2.0, 1.5});
  DloState state = MakeInitialState(model, X_WG);
  const StepOutput out = Step(model, StepInput{X_WG, true, 1e-3, &testing::EmptyScene()}, &state);
  const double W = model.mass() * 9.81;
  EXPECT_TRUE(CompareVectors(out.clamp.force, Eigen::Vector3d(0, 0, -W), 1e-12));
  // Centre of mass 0.1 m towards -x of the gripper: torque (-0.1, 0, 0) x (0, 0, -W) = (0, -0.1 W, 0).
  EXPECT_TRUE(CompareVectors(out.clamp.torque, Eigen::Vector3d(0, -0.1 * W, 0), 1e-12));
}

// Solver settings from the scene override the caller's options; the default is the direct solve.
GTEST_TEST(DloTest, SceneSolverSettingsOverrideTheDefaults) {
  world::DloSpec spec;
  spec.model = "elastic";
  spec.segments = 10;
  const DloModel plain = DloModel::FromSpec(spec).value();
  EXPECT_EQ(plain.options().solver, RodSolver::kDirect);
  EXPECT_EQ(plain.options().substeps, 1);
  spec.solver = "gauss-seidel";
  spec.substeps = 30;
  spec.iterations = 2;
  const DloModel tuned = DloModel::FromSpec(spec).value();
  EXPECT_EQ(tuned.options().solver, RodSolver::kGaussSeidel);
  EXPECT_EQ(tuned.options().substeps, 30);
  EXPECT_EQ(tuned.options().iterations, 2);
}

}  // namespace
}  // namespace virep::dlo
