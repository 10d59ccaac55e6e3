#include "common/dlo/dlo.h"

#include <gtest/gtest.h>

#include "tests/utilities/compare.h"
#include "tests/utilities/scenes.h"

namespace virep::dlo {
namespace {

using testing::CompareVectors;

// The RLO lies along the gripper's +x axis with the gripper at arc length `grasp`.
GTEST_TEST(DloTest, RigidRloFollowsTheGripperAtTheGraspPoint) {
  world::DloSpec spec;
  spec.length = 0.2;
  spec.radius = 0.004;
  spec.grasp = 0.15;
  spec.segments = 2;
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
  Step(*model, StepInput{X_WD, true, 1e-3}, &state);
  EXPECT_TRUE(CompareVectors(state.p_WN[1], X_WD * Eigen::Vector3d(-0.05, 0, 0), 1e-12));
  EXPECT_NEAR(state.time, 1e-3, 1e-15);
  // ... and not at all once released.
  const auto before = state.p_WN;
  X_WD.translation() += Eigen::Vector3d(0.1, 0, 0);
  Step(*model, StepInput{X_WD, false, 1e-3}, &state);
  EXPECT_TRUE(CompareVectors(state.p_WN[0], before[0], 0.0));
  EXPECT_FALSE(state.gripped);
}

GTEST_TEST(DloTest, RejectsBadInputAndUnsupportedModels) {
  world::DloSpec spec;
  Result<DloModel> model = DloModel::FromSpec(spec);
  ASSERT_TRUE(model.ok());
  DloState state = MakeInitialState(*model, geometry::Pose::Identity());
  geometry::Pose nan_pose = geometry::Pose::Identity();
  nan_pose.translation().x() = NAN;
  EXPECT_THROW(Step(*model, StepInput{nan_pose, true, 1e-3}, &state), std::exception);
  EXPECT_THROW(Step(*model, StepInput{geometry::Pose::Identity(), true, 0.0}, &state), std::exception);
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
