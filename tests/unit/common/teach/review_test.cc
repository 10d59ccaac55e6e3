#include "common/teach/review.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/io/scene_io.h"
#include "tests/utilities/paper_demo.h"

namespace virep::teach {
namespace {

const io::LoadedScene& PaperScene() {
  static const io::LoadedScene scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value();
  return scene;
}

class ReviewTest : public ::testing::Test {
 protected:
  const io::LoadedScene& scene_ = PaperScene();
  const Demonstration demo_ = testing::MakePaperDemo();
};

// The review replays the same session as Analyze: identical runs, transitions and states.
TEST_F(ReviewTest, AnalysisIsAnalyzes) {
  auto review = BuildReview(scene_.scene, scene_.sha256, demo_, {});
  ASSERT_TRUE(review.ok()) << review.status().message();
  auto analysis = Analyze(scene_.scene, scene_.sha256, demo_, {});
  ASSERT_TRUE(analysis.ok());
  EXPECT_EQ(review->analysis.states, analysis->states);
  ASSERT_EQ(review->analysis.runs.size(), analysis->runs.size());
  for (size_t i = 0; i < analysis->runs.size(); ++i) {
    EXPECT_EQ(review->analysis.runs[i].first, analysis->runs[i].first);
    EXPECT_EQ(review->analysis.runs[i].state.ToString(), analysis->runs[i].state.ToString());
  }
  EXPECT_EQ(review->analysis.transitions.size(), analysis->transitions.size());
}

// Frames: the first and the last sample, one per 1/60 s between, each with its sample's state,
// the gripper the analysis recorded there, and a DLO polyline of segments + 1 nodes.
TEST_F(ReviewTest, FramesAtScreenRateCarryTheirSample) {
  auto review = BuildReview(scene_.scene, scene_.sha256, demo_, {});
  ASSERT_TRUE(review.ok());
  const auto& frames = review->frames;
  ASSERT_GE(frames.size(), 3u);
  EXPECT_EQ(frames.front().index, 0);
  EXPECT_EQ(frames.back().index, static_cast<long>(demo_.samples.size()) - 1);
  const double duration = demo_.samples.back().t - demo_.samples.front().t;
  EXPECT_NEAR(static_cast<double>(frames.size()), duration * 60.0 + 2.0, 2.0);
  for (size_t i = 0; i < frames.size(); ++i) {
    const ViewFrame& f = frames[i];
    ASSERT_EQ(f.t, demo_.samples[f.index].t);
    if (i > 0 && i + 1 < frames.size()) {
      EXPECT_NEAR(f.t - frames[i - 1].t, 1.0 / 60.0, 1.5e-3) << "frame " << i;
    }
    EXPECT_EQ(f.state, review->analysis.states[f.index]) << "frame " << i;
    EXPECT_EQ(f.nodes.size(), static_cast<size_t>(scene_.scene.dlo().segments + 1));
    EXPECT_TRUE(f.X_WG.isApprox(review->analysis.gripper[f.index])) << "frame " << i;
    EXPECT_EQ(f.contacts.empty(), f.state == "N") << "frame " << i;
  }
  // The force plot: one point per 5 ms, non-negative.
  EXPECT_NEAR(static_cast<double>(review->force_t.size()), duration / 5e-3 + 1.0, 2.0);
  for (double f : review->force_norm) EXPECT_GE(f, 0.0);
}

// A demonstration longer than max_frames frames gets a longer frame period, as stated.
TEST_F(ReviewTest, LongDemonstrationGetsSparserFramesAsStated) {
  ReviewOptions options;
  options.max_frames = 50;
  auto review = BuildReview(scene_.scene, scene_.sha256, demo_, {}, options);
  ASSERT_TRUE(review.ok());
  const double duration = demo_.samples.back().t - demo_.samples.front().t;
  EXPECT_NEAR(review->frame_period, duration / 49.0, 1e-12);
  EXPECT_LE(review->frames.size(), 51u);
  EXPECT_GE(review->frames.size(), 49u);
}

TEST_F(ReviewTest, RefusesAbsurdOptions) {
  for (double period : {0.0, -1.0, std::nan(""), static_cast<double>(INFINITY)}) {
    ReviewOptions o;
    o.frame_period = period;
    EXPECT_EQ(BuildReview(scene_.scene, scene_.sha256, demo_, {}, o).status().code(), StatusCode::kInvalidArgument);
    o = ReviewOptions{};
    o.force_period = period;
    EXPECT_EQ(BuildReview(scene_.scene, scene_.sha256, demo_, {}, o).status().code(), StatusCode::kInvalidArgument);
  }
  ReviewOptions o;
  o.max_frames = 1;
  EXPECT_EQ(BuildReview(scene_.scene, scene_.sha256, demo_, {}, o).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildReview(scene_.scene, scene_.sha256, Demonstration{}, {}).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace virep::teach
