// Release validation: the paper program passes in its scene's workspace and in the paper cell;
// each rule, broken alone, is reported with the step, the field and the limit; the cell file
// is read strictly.
#include "common/program/validate.h"

#include <gtest/gtest.h>

#include "common/io/cell_json.h"
#include "common/io/demo_csv.h"
#include "common/io/file.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "tests/utilities/paper_demo.h"

namespace virep::program {
namespace {

struct Paper {
  io::LoadedScene scene;
  Program program;
};

const Paper& PaperProgram() {
  static const Paper p = [] {
    auto scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value();
    const auto demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
    Program prog = teach::Analyze(scene.scene, scene.sha256, demo, {}).value().program;
    return Paper{std::move(scene), std::move(prog)};
  }();
  return p;
}

CellLimits PaperCell() {
  const std::string path = testing::SourcePath("deploy/cells/paper-cell.json");
  return io::CellFromJson(io::ReadFile(path, 1 << 20).value(), path).value();
}

bool Has(const std::vector<std::string>& v, const std::string& what) {
  for (const auto& s : v) {
    if (s.find(what) != std::string::npos) return true;
  }
  return false;
}

GTEST_TEST(ReleaseValidationTest, PaperProgramPassesInItsCell) {
  const Paper& p = PaperProgram();
  EXPECT_TRUE(CheckForRelease(p.program, CellOfWorkspace(p.scene.scene.workspace())).empty());
  const std::vector<std::string> v = CheckForRelease(p.program, PaperCell());
  EXPECT_TRUE(v.empty()) << v.front();
}

GTEST_TEST(ReleaseValidationTest, EachRuleBrokenAloneIsNamed) {
  const Paper& p = PaperProgram();
  const CellLimits cell = PaperCell();
  const auto check = [&](Program prog, const std::string& want, CellLimits c) {
    const std::vector<std::string> v = CheckForRelease(prog, c);
    EXPECT_TRUE(Has(v, want)) << want << "; got " << (v.empty() ? "nothing" : v.front());
  };
  Program prog = p.program;
  prog.steps[1].goal.translation().x() = 0.9;
  check(prog, "step 1 (TransferTo): its goal at [900.0", cell);
  prog = p.program;
  prog.steps[1].waypoints.at(2).translation().z() = -0.01;
  check(prog, "step 1 (TransferTo): waypoint 2 at", cell);
  prog = p.program;
  prog.steps[6].max_travel = 0.5;  // Its search would end far behind the post.
  check(prog, "step 6 (EstablishContact): max_travel 0.5 m above the cell's 0.2 m", cell);
  prog = p.program;
  prog.steps[6].speed = 0.08;
  check(prog, "speed 0.08 m/s above the cap for moves in or near contact (0.05 m/s)", cell);
  prog = p.program;
  prog.steps[5].speed = 0.3;
  check(prog, "step 5 (TransferTo): speed 0.3 m/s above the cap for free motion (0.25 m/s)", cell);
  prog = p.program;
  prog.steps[2].detect.threshold = 0;
  check(prog, "step 2 (EstablishContact): a guarded move without a force threshold", cell);
  prog = p.program;
  prog.steps[2].timeout = 0;
  check(prog, "step 2 (EstablishContact): a guarded move without a timeout", cell);
  prog = p.program;
  prog.steps[2].timeout = 0.5;
  check(prog, "timeout 0.5 s shorter than its travel takes", cell);
  prog = p.program;
  prog.steps[4].valid = false;
  check(prog, "step 4 (ReleaseContact) is marked invalid", cell);
  CellLimits near = cell;
  near.reach = 0.3;
  check(p.program, "beyond its reach of 0.3 m", near);
  // Nothing else is reported for one broken rule.
  prog = p.program;
  prog.steps[6].speed = 0.08;
  EXPECT_EQ(CheckForRelease(prog, cell).size(), 1u);
}

GTEST_TEST(ReleaseValidationTest, CellFilesAreReadStrictly) {
  const auto bad = [](const std::string& text, const std::string& want) {
    auto c = io::CellFromJson(text, "cell.json");
    ASSERT_FALSE(c.ok()) << text;
    EXPECT_NE(c.status().message().find(want), std::string::npos) << c.status().message();
  };
  bad("{}", "$.format");
  bad(R"({"format":"virep-cell/1"})", "$.workspace: missing");
  bad(R"({"format":"virep-cell/1","workspace":{"min":[0,0,0],"max":[1,1,0]}})", "min must be below max");
  bad(R"({"format":"virep-cell/1","workspace":{"min":[0,0,0],"max":[1,1,1]},"reach":1})", "$.reach: needs a base");
  bad(R"({"format":"virep-cell/1","workspace":{"min":[0,0,0],"max":[1,1,1]},"max_speed_contact":-1})",
      "$.max_speed_contact: must be in (0");
  bad(R"({"format":"virep-cell/1","workspace":{"min":[0,0,0],"max":[1,1,1]},"speed":1})", "speed");
  bad("{", "malformed JSON");
  const CellLimits c = PaperCell();
  EXPECT_EQ(c.name, "cell \"paper cell\"");
  EXPECT_DOUBLE_EQ(c.reach, 0.85);
  ASSERT_TRUE(c.base.has_value());
}

}  // namespace
}  // namespace virep::program
