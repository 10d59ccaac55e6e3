#include "common/io/analysis_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "tests/utilities/paper_demo.h"

namespace virep::io {
namespace {

// The analysis JSON carries the fields of architecture.md §4.3 with the right types.
GTEST_TEST(AnalysisJsonTest, ContractFieldsArePresent) {
  auto scene = ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json"));
  ASSERT_TRUE(scene.ok());
  teach::Demonstration demo = testing::MakePaperDemo();
  auto result = teach::Analyze(scene->scene, scene->sha256, demo, {});
  ASSERT_TRUE(result.ok());
  const auto j = nlohmann::json::parse(AnalysisToJson(*result, true));
  EXPECT_EQ(j["format"], "virep-analysis/1");
  EXPECT_EQ(j["samples"], static_cast<long>(demo.samples.size()));
  ASSERT_TRUE(j["runs"].is_array());
  EXPECT_EQ(j["runs"][0]["first"], 0);
  EXPECT_EQ(j["runs"][0]["state"], "E/F,7");
  EXPECT_TRUE(j["runs"][0]["stable"].is_boolean());
  ASSERT_TRUE(j["transitions"].is_array());
  EXPECT_TRUE(j["transitions"][0]["via"].is_null());
  EXPECT_EQ(j["transitions"][0]["from"], "E/F,7");
  EXPECT_TRUE(j["transitions"][0]["first"].is_number_integer());
  EXPECT_TRUE(j["transitions"][0]["skill"].is_string());
  EXPECT_EQ(j["program"]["format"], "virep-program/1");
  EXPECT_EQ(j["program"]["provenance"]["scene"]["sha256"], scene->sha256);
  EXPECT_EQ(j["states"].size(), demo.samples.size());
  const auto& step = j["program"]["steps"][2];
  EXPECT_EQ(step["skill"], "EstablishContact");
  EXPECT_EQ(step["goal"]["q"].size(), 4u);
  EXPECT_EQ(step["detect"]["alpha"].size(), 6u);
  EXPECT_FALSE(nlohmann::json::parse(AnalysisToJson(*result, false)).contains("states"));
}

}  // namespace
}  // namespace virep::io
