// The paper's experiment (section 5, Table 1) reproduced end to end from the shipped scene and
// demonstration, also with tremor (several seeds), in a moved copy of the cell, and with a hand
// that hovers at the contact distance.
#include <gtest/gtest.h>

#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "common/teach/tremor.h"
#include "tests/utilities/paper_demo.h"

namespace virep {
namespace {

const std::vector<std::string> kTable1 = {
    "E/F,7", "N", "V/F,4", "E/F,4", "N", "E/F,5", "E/F,5 & E/F,6", "V/F,1 & E/F,5 & E/F,6",
    "V/F,1 & E/F,5", "V/F,1 & E/F,2 & E/F,5"};

class PaperTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json"));
    ASSERT_TRUE(scene.ok()) << scene.status().ToString();
    scene_ = std::make_unique<io::LoadedScene>(*std::move(scene));
    auto demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv"));
    ASSERT_TRUE(demo.ok()) << demo.status().ToString();
    demo_ = *std::move(demo);
  }
  std::vector<std::string> Runs(const world::Scene& scene, const teach::Demonstration& demo,
                                teach::AnalysisResult* out = nullptr) {
    auto r = teach::Analyze(scene, scene_->sha256, demo, {});
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (!r.ok()) return {};
    std::vector<std::string> states;
    for (const auto& run : r->runs) states.push_back(run.state.ToString());
    if (out) *out = *std::move(r);
    return states;
  }
  std::unique_ptr<io::LoadedScene> scene_;
  teach::Demonstration demo_;
};

TEST_F(PaperTest, ShippedDemonstrationReproducesTable1) {
  teach::AnalysisResult r;
  EXPECT_EQ(Runs(scene_->scene, demo_, &r), kTable1);
  // Nine transitions, all valid, with the skills of the program.
  ASSERT_EQ(r.transitions.size(), 9u);
  const std::vector<std::string> skills = {
      "ReleaseContact", "EstablishContact", "LayDown", "ReleaseContact", "EstablishContact",
      "EstablishContact", "EstablishContact", "ReleaseContact", "EstablishContact"};
  for (size_t i = 0; i < skills.size(); ++i) {
    EXPECT_TRUE(r.transitions[i].valid) << i;
    EXPECT_EQ(r.transitions[i].skill, skills[i]) << i;
  }
  // Two transfers through free space are part of the program.
  int transfers = 0;
  for (const auto& s : r.program.steps) transfers += s.skill == "TransferTo";
  EXPECT_EQ(transfers, 2);
  EXPECT_TRUE(r.warnings.empty());
}

TEST_F(PaperTest, TremorDoesNotChangeTheRuns) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    SCOPED_TRACE(seed);
    teach::TremorParams p;
    p.seed = seed;
    // Seeds alternate between the whole range and its strong end (0.4-0.5 mm, more noise).
    if (seed % 2 == 0) {
      p.min_amplitude = 0.4e-3;
      p.noise_sigma = 0.05e-3;
    }
    EXPECT_EQ(Runs(scene_->scene, teach::AddTremor(demo_, p)), kTable1);
  }
}

TEST_F(PaperTest, MovedCellGivesTheSameRuns) {
  const geometry::Pose X_AW = geometry::MakePose(
      {0.7, -1.2, 0.3}, Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.2, 0.3, 0.9).normalized()).toRotationMatrix());
  teach::Demonstration moved = demo_;
  for (auto& s : moved.samples) s.X_WD = X_AW * s.X_WD;
  EXPECT_EQ(Runs(scene_->scene.Transformed(X_AW), moved), kTable1);
}

// The operator tries to hold the tip just off the plate (0.75 mm, inside the hysteresis band)
// with tremor: raw states flicker between N and V/F,4, the validated runs do not.
TEST_F(PaperTest, HoveringHandFlickersOnlyInTheRawStates) {
  teach::Demonstration hover;
  for (int i = 0; i < 3500; ++i) {
    // Tip V0 approaches the front post (0.5 s), hovers 0.75 mm in front of it (2 s), then
    // presses on it (1 s); the RLO is yawed 70 degrees as in the demonstration.
    double gap = 0.00075;
    if (i < 500) gap += 0.02 * (500 - i) / 500.0;
    if (i >= 2500) gap = -0.0003;
    const Eigen::Vector3d tip(0.16 + 0.004 + gap, -0.09, 0.07);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(70.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    hover.samples.push_back(teach::DemoSample{i * 1e-3, geometry::MakePose(tip + 0.2 * R.col(0), R), true});
  }
  teach::TremorParams p;
  p.seed = 11;
  p.min_amplitude = 0.45e-3;
  p.max_amplitude = 0.5e-3;
  const teach::Demonstration shaky = teach::AddTremor(hover, p);
  // The RLO is picked up where the hand starts (architecture.md §4.2).
  world::DloSpec spec = scene_->scene.dlo();
  spec.initial_gripper = shaky.samples.front().X_WD;
  const world::Scene scene =
      world::Scene::Make("hover", scene_->scene.gravity(), scene_->scene.objects(), spec).value();
  auto r = teach::Analyze(scene, "", shaky, {});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  int raw_changes = 0;
  for (size_t i = 1; i < r->states.size(); ++i) raw_changes += r->states[i] != r->states[i - 1];
  EXPECT_GT(raw_changes, 4);  // The raw signal does flicker ...
  std::string dump;
  for (const auto& run : r->runs) dump += run.state.ToString() + " [" + std::to_string(run.first) + "-" + std::to_string(run.last) + "] ";
  ASSERT_EQ(r->runs.size(), 2u) << dump;  // ... the runs do not.
  EXPECT_EQ(r->runs[0].state.ToString(), "N");
  EXPECT_EQ(r->runs[1].state.ToString(), "V/F,4");
}

}  // namespace
}  // namespace virep

namespace virep {
namespace {

// The paper prototype's kinematic RLO gives the same Table 1 as the default proxy body.
TEST_F(PaperTest, KinematicPrototypeRloAlsoReproducesTable1) {
  ASSERT_TRUE(scene_->scene.dlo().proxy.value_or(true));  // the shipped scene: the proxy
  auto kinematic = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4-kinematic.json"));
  ASSERT_TRUE(kinematic.ok()) << kinematic.status().ToString();
  ASSERT_EQ(kinematic->scene.dlo().proxy, std::optional<bool>(false));
  EXPECT_EQ(Runs(kinematic->scene, demo_), kTable1);
}

}  // namespace
}  // namespace virep
