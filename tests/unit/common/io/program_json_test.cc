#include "common/io/program_json.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/io/analysis_json.h"
#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "tests/utilities/paper_demo.h"

namespace virep::io {
namespace {

const std::string& PaperProgramJson() {
  static const std::string json = [] {
    const LoadedScene scene = ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value();
    const teach::Demonstration demo = ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
    return ProgramToJson(teach::Analyze(scene.scene, scene.sha256, demo, {}).value().program, 2);
  }();
  return json;
}

// Equal JSON values, numbers within 1e-12; `where` gets the path of the first difference.
bool SameJson(const nlohmann::json& a, const nlohmann::json& b, const std::string& path, std::string* where) {
  if (a.is_number() && b.is_number()) {
    if (std::abs(a.get<double>() - b.get<double>()) <= 1e-12) return true;
  } else if (a.type() == b.type() && a.is_array() && a.size() == b.size()) {
    for (size_t i = 0; i < a.size(); ++i) {
      if (!SameJson(a[i], b[i], path + "[" + std::to_string(i) + "]", where)) return false;
    }
    return true;
  } else if (a.type() == b.type() && a.is_object() && a.size() == b.size()) {
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key) || !SameJson(value, b[key], path + "." + key, where)) return false;
    }
    return true;
  } else if (a == b) {
    return true;
  }
  *where = path + ": " + a.dump() + " vs " + b.dump();
  return false;
}

// What the writer writes the reader reads, and writing it again gives the same bytes.
GTEST_TEST(ProgramJsonTest, ThePaperProgramRoundTrips) {
  const Result<program::Program> p = ProgramFromJson(PaperProgramJson(), "paper.json");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->steps.size(), 11u);
  // Poses pass through a rotation matrix: quaternion digits may differ in the last place.
  std::string where;
  EXPECT_TRUE(SameJson(nlohmann::json::parse(ProgramToJson(*p, 2)), nlohmann::json::parse(PaperProgramJson()), "$", &where))
      << where;
}

std::string Edit(const std::string& from, const std::string& to) {
  std::string s = PaperProgramJson();
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

// The first "key": value with value replaced by `to`.
std::string EditValue(const std::string& key, const std::string& to) {
  std::string s = PaperProgramJson();
  const size_t at = s.find("\"" + key + "\": ");
  EXPECT_NE(at, std::string::npos) << key;
  const size_t begin = at + key.size() + 4, end = s.find_first_of(",\n", begin);
  return s.replace(begin, end - begin, to);
}

// An unload's release travel is written with it; a program written before it existed reads the
// clearance every release then had.
GTEST_TEST(ProgramJsonTest, ReleaseTravelIsWrittenForUnloadsAndDefaultsToTheClearance) {
  const program::Program p = ProgramFromJson(PaperProgramJson(), "paper.json").value();
  ASSERT_EQ(p.steps[0].detect.rule, "unload");
  EXPECT_NE(PaperProgramJson().find("\"release_travel\": 0.002"), std::string::npos);
  const std::string old = Edit("\"release_travel\": 0.002,", "");
  const program::Program q = ProgramFromJson(old, "old.json").value();
  EXPECT_EQ(q.steps[0].detect.release_travel, program::kReleaseClearance);
  const program::Program r = ProgramFromJson(EditValue("release_travel", "0.0125"), "edited.json").value();
  EXPECT_EQ(r.steps[0].detect.release_travel, 0.0125);
}

// A turn's margin is written with its rotation; a program written before it existed reads the
// margin every turn then had.
GTEST_TEST(ProgramJsonTest, TurnMarginIsWrittenWithTheRotationAndDefaultsToTheFixedOne) {
  const program::Program p = ProgramFromJson(PaperProgramJson(), "paper.json").value();
  ASSERT_EQ(p.steps[3].skill, "LayDown");
  EXPECT_GT(p.steps[3].turn_margin, 0.02);
  EXPECT_LT(p.steps[3].turn_margin, program::kTurnMargin);
  const size_t at = PaperProgramJson().find("\"margin\": ");
  ASSERT_NE(at, std::string::npos);
  std::string old = PaperProgramJson();
  old.erase(at, old.find('\n', at) + 1 - at);  // "margin": x, (pivot_tool follows)
  const program::Program q = ProgramFromJson(old, "old.json").value();
  EXPECT_EQ(q.steps[3].turn_margin, program::kTurnMargin);
}

// A malformed, truncated or hand-edited program is refused with the JSON path of the fault.
GTEST_TEST(ProgramJsonTest, BadProgramsAreRefusedWithTheirPath) {
  struct Case {
    std::string text, expect;
  };
  const std::string& good = PaperProgramJson();
  const std::vector<Case> cases = {
      {"", "malformed JSON"},
      {good.substr(0, good.size() / 2), "malformed JSON"},
      {"[]", "$: expected an object"},
      {Edit("virep-program/1", "virep-program/9"), "$.format: expected \"virep-program/1\""},
      {Edit("\"skill\": \"ReleaseContact\"", "\"skill\": \"ReleaseContact\", \"colour\": 1"), "$.steps[0].colour: unknown key"},
      {Edit("\"skill\": \"ReleaseContact\"", "\"skill\": \"Teleport\""), "Teleport"},
      {EditValue("speed", "\"fast\""), "$.steps[0].speed: expected a number"},
      {EditValue("speed", "-0.05"), "speed"},
      {Edit("\"retries\": 1", "\"retries\": 1e3"), "$.steps[0].on_fail.retries: expected an integer"},
      {Edit("\"retries\": 1", "\"retries\": 1000"), "$.steps[0].on_fail.retries: must be in [0, 100]"},
      {Edit("\"index\": 0", "\"index\": 99999999999"), "$.steps[0].index: out of range"},
      {Edit("\"shape\": \"kink\"", "\"shape\": \"wobble\""), "$.steps[0].detect.shape"},
      {Edit("\"valid\": true", "\"valid\": \"yes\""), "$.steps[0].valid: expected true or false"},
      {Edit("\"kind\": \"face\"", "\"kind\": \"blob\""), "kind: expected face, edge or vertex"},
      {EditValue("release_travel", "-0.001"), "steps[0].detect.release_travel must be in [0, max_travel]"},
      {EditValue("release_travel", "0.5"), "release_travel must be in [0, max_travel]"},
      {EditValue("release_travel", "\"far\""), "$.steps[0].detect.release_travel: expected a number"},
      {Edit("\"release_travel\": 0.002,", "\"release_travel\": 0.002, \"confirm_travel\": -1,"), "detect.confirm_travel must be in [0, max_travel]"},
      {EditValue("margin", "0.2"), "steps[3].rotation.margin must be in [0, 10] degrees"},
      {EditValue("margin", "-0.01"), "rotation.margin must be in [0, 10] degrees"},
      {EditValue("margin", "null"), "$.steps[3].rotation.margin: expected a number"},
  };
  for (const Case& c : cases) {
    const Result<program::Program> p = ProgramFromJson(c.text, "bad.json");
    ASSERT_FALSE(p.ok()) << c.expect;
    EXPECT_EQ(p.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(p.status().message().find("bad.json"), std::string::npos) << p.status().message();
    EXPECT_NE(p.status().message().find(c.expect), std::string::npos) << "expected \"" << c.expect << "\" in "
                                                                      << p.status().message();
  }
}

}  // namespace
}  // namespace virep::io
