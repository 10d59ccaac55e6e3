#include "common/io/review_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/io/scene_io.h"
#include "tests/utilities/paper_demo.h"

namespace virep::io {
namespace {

// The document the view reads: the scene's hulls as given, frames rounded to 0.01 mm, the
// analysis with per-sample states.
TEST(ReviewJsonTest, CarriesSceneFramesAndAnalysis) {
  const LoadedScene scene = ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value();
  const teach::Demonstration demo = testing::MakePaperDemo();
  const teach::Review review = teach::BuildReview(scene.scene, scene.sha256, demo, {}).value();
  const auto j = nlohmann::json::parse(ReviewToJson(scene.scene, review, {scene.sha256, "paper"}));
  EXPECT_EQ(j["format"], "virep-review/1");
  EXPECT_EQ(j["demo"], "paper");
  EXPECT_EQ(j["scene"]["sha256"], scene.sha256);
  ASSERT_EQ(j["scene"]["objects"].size(), scene.scene.objects().size());
  for (size_t i = 0; i < scene.scene.objects().size(); ++i) {
    const auto& o = scene.scene.objects()[i];
    const auto& jo = j["scene"]["objects"][i];
    EXPECT_EQ(jo["id"], o.id);
    EXPECT_EQ(jo["group"], o.group);
    ASSERT_EQ(jo["vertices"].size(), o.shape.vertices().size());
    ASSERT_EQ(jo["faces"].size(), o.shape.faces().size());
    for (size_t v = 0; v < o.shape.vertices().size(); ++v) {
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(jo["vertices"][v][k].get<double>(), o.shape.vertices()[v][k], 5e-6);
    }
    EXPECT_EQ(jo["faces"][0].get<std::vector<int>>(), o.shape.faces()[0].vertices);
  }
  ASSERT_EQ(j["frames"].size(), review.frames.size());
  for (size_t i = 0; i < review.frames.size(); i += 97) {
    const auto& f = review.frames[i];
    const auto& jf = j["frames"][i];
    EXPECT_EQ(jf["sample"], f.index);
    EXPECT_EQ(jf["state"], f.state);
    EXPECT_EQ(jf["contacts"].size(), f.contacts.size());
    for (size_t n = 0; n < f.nodes.size(); ++n) {
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(jf["nodes"][n][k].get<double>(), f.nodes[n][k], 5e-6);
    }
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(jf["force"][k].get<double>(), f.force[k], 5e-5);
  }
  EXPECT_EQ(j["force"].size(), review.force_t.size());
  EXPECT_EQ(j["analysis"]["format"], "virep-analysis/1");
  EXPECT_EQ(j["analysis"]["runs"].size(), review.analysis.runs.size());
  EXPECT_EQ(j["analysis"]["states"].size(), review.analysis.states.size());
}

}  // namespace
}  // namespace virep::io
