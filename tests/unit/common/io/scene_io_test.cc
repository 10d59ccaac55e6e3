#include "common/io/scene_io.h"

#include <gtest/gtest.h>

#include "tests/utilities/paper_demo.h"

namespace virep::io {
namespace {

const char* kGood = R"({
  "format": "virep-scene/1", "name": "t",
  "objects": [
    {"id": 1, "name": "a", "box": {"size": [0.1, 0.1, 0.1], "pose": {"p": [0, 0, 0.05], "q": [1, 0, 0, 0]}}},
    {"id": 8, "name": "wedge", "convex": {"vertices": [[0,0,0], [0.1,0,0], [0,0.1,0], [0,0,0.1]],
                                          "pose": {"p": [1, 0, 0]}}}
  ],
  "dlo": {"model": "rigid", "length": 0.2, "radius": 0.004, "grasp": 0.2,
          "initial_gripper": {"p": [0.6, 0.0, 0.105]}}
})";

// Replaces the first occurrence of `from` in kGood by `to`.
std::string Edit(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const size_t pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

GTEST_TEST(SceneIoTest, ParsesShapesPosesAndDlo) {
  Result<LoadedScene> r = ParseScene(kGood, "good.json");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const world::Scene& s = r->scene;
  ASSERT_EQ(s.objects().size(), 2u);
  EXPECT_EQ(s.objects()[1].id, 8);
  EXPECT_EQ(s.objects()[1].shape.faces().size(), 4u);
  EXPECT_NEAR(s.objects()[1].shape.aabb().lo.x(), 1.0, 1e-12);  // Pose applied.
  EXPECT_NEAR(s.objects()[0].shape.aabb().hi.z(), 0.1, 1e-12);
  EXPECT_NEAR(s.dlo().initial_gripper.translation().z(), 0.105, 1e-12);
  EXPECT_EQ(s.dlo().substeps, 0);  // Not given: the solver default.
  auto tuned = ParseScene(Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"substeps\": 40, \"damping\": 1.5, \"solver\": \"gauss-seidel\""), "t.json");
  ASSERT_TRUE(tuned.ok()) << tuned.status().ToString();
  EXPECT_EQ(tuned->scene.dlo().substeps, 40);
  EXPECT_EQ(tuned->scene.dlo().solver, "gauss-seidel");
  EXPECT_DOUBLE_EQ(tuned->scene.dlo().damping, 1.5);
  // Friction per object (issue 10); absent: the DLO model's defaults (negative here).
  EXPECT_LT(s.objects()[0].friction_static, 0);
  auto rubber = ParseScene(Edit("\"box\": {\"size\"", "\"friction\": {\"static\": 1.1, \"dynamic\": 0.9}, \"box\": {\"size\""), "t.json");
  ASSERT_TRUE(rubber.ok()) << rubber.status().ToString();
  EXPECT_DOUBLE_EQ(rubber->scene.objects()[0].friction_static, 1.1);
  EXPECT_DOUBLE_EQ(rubber->scene.objects()[0].friction_dynamic, 0.9);
  EXPECT_EQ(r->sha256.size(), 64u);
  // Content address: whitespace does not change the hash, content does.
  std::string spaced = kGood;
  spaced.insert(1, "\n   ");
  EXPECT_EQ(ParseScene(spaced, "x").value().sha256, r->sha256);
  EXPECT_NE(ParseScene(Edit("\"t\"", "\"u\""), "x").value().sha256, r->sha256);
}

GTEST_TEST(SceneIoTest, BadInputNamesFileAndJsonPath) {
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"", "malformed JSON"},
      {"{", "malformed JSON"},
      {"[1, 2]", "$: expected an object"},
      {Edit("\"name\": \"t\"", "\"name\": \"t\", \"colour\": 1"), "$.colour: unknown key"},
      {Edit("virep-scene/1", "virep-scene/2"), "$.format"},
      {Edit("\"id\": 8", "\"id\": 1"), "duplicate"},
      {Edit("\"id\": 8", "\"id\": \"8\""), "$.objects[1].id: expected an integer"},
      {Edit("\"id\": 8", "\"id\": -8"), "must be positive"},
      {Edit("[0.1, 0.1, 0.1]", "[0.1, 0.1]"), "$.objects[0].box.size: expected an array of 3"},
      {Edit("[0.1, 0.1, 0.1]", "[0.1, 0.0, 0.1]"), "$.objects[0].box"},
      {Edit("[0.1, 0.1, 0.1]", "[0.1, 1e999, 0.1]"), "number overflow"},
      {Edit("\"q\": [1, 0, 0, 0]", "\"q\": [2, 0, 0, 0]"), "$.objects[0].box.pose: quaternion"},
      {Edit("[0,0,0], [0.1,0,0], [0,0.1,0], [0,0,0.1]", "[0,0,0], [0.1,0,0], [0,0.1,0], [0.1,0.1,0]"),
       "$.objects[1].convex: convex hull failed"},
      {Edit("[0,0,0], [0.1,0,0], [0,0.1,0], [0,0,0.1]", "[0,0,0], [0.1,0,0], [0,0.1,0], [0,0,0.1], [0.01,0.01,0.01]"),
       "not convex"},
      {Edit("\"box\": {\"size\"", "\"convex\": {\"vertices\": []}, \"box\": {\"size\""), "exactly one shape"},
      {Edit("\"radius\": 0.004", "\"radius\": \"thick\""), "$.dlo.radius: expected a number"},
      {Edit("\"grasp\": 0.2", "\"grasp\": 0.5"), "dlo.grasp"},
      {Edit("\"model\": \"rigid\"", "\"model\": \"jelly\""), "dlo.model"},
      {Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"substeps\": 0"), "$.dlo.substeps: must be >= 1"},
      {Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"damping\": -2"), "$.dlo.damping"},
      {Edit("\"box\": {\"size\"", "\"friction\": {\"static\": 0.3, \"dynamic\": 0.5}, \"box\": {\"size\""),
       "$.objects[0].friction.dynamic: must not exceed the static coefficient"},
      {Edit("\"box\": {\"size\"", "\"friction\": {\"static\": 30}, \"box\": {\"size\""), "$.objects[0].friction.static: must be in [0, 2.0]"},
      {Edit("\"box\": {\"size\"", "\"friction\": {\"static\": 0.3}, \"box\": {\"size\""), "$.objects[0].friction.dynamic: missing"},
      {Edit("\"box\": {\"size\"", "\"friction\": {\"static\": 0.3, \"dynamic\": 0.1, \"rolling\": 1}, \"box\": {\"size\""),
       "$.objects[0].friction.rolling: unknown key"},
      {Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"solver\": \"cg\""), "$.dlo.solver: expected \"direct\""},
      {Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"inextensible\": 1"), "$.dlo.inextensible"},
      {Edit("\"initial_gripper\": {\"p\": [0.6, 0.0, 0.105]}", "\"initial_gripper\": {\"p\": [0.6, 0.0]}"),
       "$.dlo.initial_gripper.p"},
      // Finite but absurd values (units, typos) are refused with the path (SceneRanges).
      {Edit("\"name\": \"t\"", "\"name\": \"t\", \"gravity\": [0, 0, -1e308]"), "$.gravity must be finite and at most 100"},
      {Edit("\"name\": \"t\"", "\"name\": \"t\", \"gravity\": [0, 0, -101]"), "$.gravity must be"},
      {Edit("[0.1, 0.1, 0.1]", "[0.1, 1e308, 0.1]"), "$.objects[0] reaches beyond 1000 m"},
      {Edit("\"p\": [1, 0, 0]", "\"p\": [1000.2, 0, 0]"), "$.objects[1] reaches beyond 1000 m"},
      {Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"density\": 1e30"), "$.dlo.density must be in [1, 1e5]"},
      {Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"density\": 0.5"), "$.dlo.density"},
      {Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"youngs_modulus\": 1e14"), "$.dlo.youngs_modulus"},
      {Edit("\"model\": \"rigid\"", "\"model\": \"rigid\", \"damping\": 2e4"), "$.dlo.damping"},
      {Edit("\"length\": 0.2, \"radius\": 0.004, \"grasp\": 0.2", "\"length\": 101, \"radius\": 0.004, \"grasp\": 0.2"),
       "$.dlo.length must be in [0.001, 100]"},
      {Edit("\"radius\": 0.004", "\"radius\": 5e-6"), "$.dlo.radius must be >= 1e-5"},
      {Edit("\"p\": [0.6, 0.0, 0.105]", "\"p\": [0.6, 0.0, 1e4]"), "$.dlo.initial_gripper must be finite and within 1000"},
      {Edit("\"name\": \"t\"", "\"name\": \"t\", \"workspace\": {\"min\": [0, 0, 0]}"), "$.workspace: needs"},
      {Edit("\"name\": \"t\"", "\"name\": \"t\", \"workspace\": {\"min\": [0, 0, 0], \"max\": [1, 1, 1], \"z\": 1}"),
       "$.workspace.z: unknown key"},
      {Edit("\"name\": \"t\"", "\"name\": \"t\", \"workspace\": {\"min\": [1, -1, 0], \"max\": [0, 1, 1]}"),
       "$.workspace must have min < max"},
      {Edit("\"name\": \"t\"", "\"name\": \"t\", \"workspace\": {\"min\": [-1, -1, 0.2], \"max\": [1, 1, 1]}"),
       "$.workspace must contain dlo.initial_gripper"},
  };
  for (const Case& c : cases) {
    Result<LoadedScene> r = ParseScene(c.text, "bad.json");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("bad.json"), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos)
        << "expected \"" << c.expect << "\" in: " << r.status().message();
  }
}

// The workspace: given, or the objects' and initial gripper's box grown by max(1 m, 2 L).
GTEST_TEST(SceneIoTest, WorkspaceIsTheGivenBoxOrTheSceneGrownByAMetre) {
  const world::Scene by_default = ParseScene(kGood, "good.json").value().scene;
  EXPECT_FALSE(by_default.explicit_workspace());
  // Objects span x in [-0.05, 1.1], y in [-0.05, 0.1], z in [0, 0.1]; the gripper is inside.
  EXPECT_NEAR(by_default.workspace().lo.x(), -1.05, 1e-12);
  EXPECT_NEAR(by_default.workspace().hi.x(), 2.1, 1e-12);
  EXPECT_NEAR(by_default.workspace().lo.z(), -1.0, 1e-12);
  EXPECT_NEAR(by_default.workspace().hi.z(), 1.105, 1e-12);
  const std::string given = Edit("\"name\": \"t\"", "\"name\": \"t\", \"workspace\": {\"min\": [-1, -2, 0], \"max\": [1, 2, 3]}");
  const world::Scene scene = ParseScene(given, "given.json").value().scene;
  EXPECT_TRUE(scene.explicit_workspace());
  EXPECT_EQ(scene.workspace().lo, Eigen::Vector3d(-1, -2, 0));
  EXPECT_EQ(scene.workspace().hi, Eigen::Vector3d(1, 2, 3));
}

GTEST_TEST(SceneIoTest, ReadsThePaperSceneAndReportsMissingFiles) {
  Result<LoadedScene> r = ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->scene.objects().size(), 7u);
  Result<LoadedScene> missing = ReadSceneFile("/nonexistent/scene.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/scene.json"), std::string::npos);
}

}  // namespace
}  // namespace virep::io
