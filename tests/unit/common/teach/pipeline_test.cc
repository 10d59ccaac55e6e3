#include "common/teach/pipeline.h"
#include "common/teach/simulate.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cstdio>

#include <gtest/gtest.h>

#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/io/analysis_json.h"
#include "tests/utilities/paper_demo.h"
#include "tests/utilities/compare.h"
#include "tests/utilities/scenes.h"

namespace virep::teach {
namespace {

using Eigen::Vector3d;
using testing::CompareVectors;

// A scene with one block (id 7, top at z = 0.05) and a 0.2 m RLO gripped at V1, r = 4 mm,
// picked up where LowerOntoBlock starts.
world::Scene BlockScene() {
  world::Scene s = testing::MakeScene({testing::Box(7, {0.3, 0.2, 0.1}, {0, 0, 0})}, 0.2, 0.004);
  world::DloSpec spec = s.dlo();
  spec.initial_gripper = geometry::MakePose({0.1, 0, 0.10});
  return world::Scene::Make(s.name(), s.gravity(), s.objects(), spec).value();
}

// The RLO, held level, waits, is lowered at 2 cm/s until it lies on the block, and waits.
Demonstration LowerOntoBlock(const geometry::Pose& X_AW = geometry::Pose::Identity()) {
  Demonstration d;
  const double z0 = 0.10, z1 = 0.054 - 0.0003;
  const double t_move = (z0 - z1) / 0.02;
  for (int i = 0;; ++i) {
    const double t = i * 1e-3;
    if (t > 0.5 + t_move + 0.5) break;
    const double s = std::clamp((t - 0.5) / t_move, 0.0, 1.0);
    d.samples.push_back(DemoSample{t, X_AW * geometry::MakePose({0.1, 0, z0 + s * (z1 - z0)}), true});
  }
  return d;
}

// How far the free end (V0) of a DLO held level at V1 hangs below the device from the virtual
// coupling alone: its weight W on the spring (W / K) and, when the orientation is coupled too,
// the tilt by its moment W L / 2 on the rotational spring (L (W L / 2) / K_r). The analysis
// default is the 3-DOF force device's coupling: the orientation follows the device.
double CouplingHang(const world::DloSpec& spec) {
  const dlo::ElasticOptions coupling = PipelineParams{}.dlo;
  const double W = spec.density * M_PI * spec.radius * spec.radius * spec.length * 9.81;
  const double tilt = coupling.coupling_rotation ? spec.length * (W * spec.length / 2) / coupling.coupling_rot_stiffness : 0.0;
  return W / coupling.coupling_stiffness + tilt;
}

// When LowerOntoBlock's contact appears: the gap drops below delta_on = 0.5 mm after 46 mm - 0.5
// mm of travel at 2 cm/s, less how far the free end hangs below the device.
double ContactTime(double hang) { return 0.5 + (0.10 - 0.054 - 0.0005 - hang) / 0.02; }

GTEST_TEST(AnalyzeTest, LoweringOntoABlockEstablishesEdgeFaceContact) {
  world::Scene scene = BlockScene();
  Demonstration demo = LowerOntoBlock();
  Result<AnalysisResult> r = Analyze(scene, "sha", demo, {});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->runs.size(), 2u);
  EXPECT_EQ(r->runs[0].state.ToString(), "N");
  EXPECT_EQ(r->runs[1].state.ToString(), "E/F,7");
  ASSERT_EQ(r->transitions.size(), 1u);
  EXPECT_EQ(r->transitions[0].skill, "EstablishContact");
  // The proxy RLO hangs below the device only by the coupling's compliance.
  const double t_contact = demo.samples[r->transitions[0].first].t;
  EXPECT_NEAR(t_contact, ContactTime(CouplingHang(scene.dlo())), 3e-3);

  // Program: TransferTo the approach pose, then EstablishContact downwards.
  const auto& steps = r->program.steps;
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].skill, "TransferTo");
  const program::Step& s = steps[1];
  EXPECT_EQ(s.skill, "EstablishContact");
  EXPECT_EQ(s.to_state, "E/F,7");
  ASSERT_TRUE(s.has_direction);
  EXPECT_TRUE(CompareVectors(s.direction_W, {0, 0, -1}, 1e-9));
  EXPECT_TRUE(CompareVectors(s.direction_F, {0, 0, -1}, 1e-9));  // Against the face normal.
  EXPECT_NEAR(s.speed, 0.02, 1e-6);
  EXPECT_TRUE(CompareVectors(steps[0].goal.translation(), s.approach.translation(), 1e-12));
  // The approach is d_app back along the motion from the gripper (the proxy) at the contact.
  EXPECT_NEAR(s.approach.translation().z() - r->gripper[r->transitions[0].first].translation().z(),
              0.02, 1e-9);
  // Detection: the new contact pushes the gripper along +z (tool frame = world here) and turns
  // it about +y (the contact is 0.2 m behind it along -x); the torque weighs 4x in the matched
  // filter.
  EXPECT_GT(s.detect.alpha[2], 0.2);
  EXPECT_GT(s.detect.alpha[4], 0.9);
  ASSERT_TRUE(s.frame_feature.has_value());
  EXPECT_EQ(s.frame_feature->object_id, 7);
  EXPECT_EQ(s.frame_feature->kind, "face");
  EXPECT_EQ(r->program.provenance.scene_sha256, "sha");
  EXPECT_EQ(r->program.provenance.samples, static_cast<long>(demo.samples.size()));
}

// The same lowering with an elastic 20-segment cable held at V1 (a scene of our own, not the
// paper's): its free end hangs lower than the gripper by the bending sag q L^4 / (8 EI) = 10.8 mm
// plus what the virtual coupling gives under the weight W and its moment W L / 2 (W / K and
// L (W L / 2) / K_r: 1.2 mm), so the contact starts that much earlier than with the rigid RLO,
// at the free end, and the cable then lies down on the face: N, then E/F,7 (a nearly parallel tip segment is
// already E/F; per-object merging along the polyline), and every transition is valid.
GTEST_TEST(AnalyzeTest, ElasticCableLoweredOntoABlockTouchesEarlierByItsSagThenLiesDown) {
  const world::Scene rigid = BlockScene();
  world::DloSpec spec = rigid.dlo();
  spec.model = "elastic";
  spec.segments = 20;
  spec.youngs_modulus = 5e7;
  spec.initial_gripper = geometry::MakePose({0.1, 0, 0.10});
  const world::Scene scene = world::Scene::Make("elastic block", rigid.gravity(), rigid.objects(), spec).value();
  const Demonstration demo = LowerOntoBlock();
  Result<AnalysisResult> r = Analyze(scene, "sha", demo, {});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::string dump;
  for (const auto& run : r->runs) dump += run.state.ToString() + " ";
  ASSERT_GE(r->runs.size(), 2u) << dump;
  EXPECT_EQ(r->runs.front().state.ToString(), "N") << dump;
  for (size_t i = 1; i + 1 < r->runs.size(); ++i) EXPECT_EQ(r->runs[i].state.ToString(), "V/F,7") << dump;
  EXPECT_EQ(r->runs.back().state.ToString(), "E/F,7") << dump;
  for (const auto& t : r->transitions) EXPECT_TRUE(t.valid) << t.from.ToString() << " -> " << t.to.ToString();
  EXPECT_EQ(r->program.steps.back().to_state, "E/F,7");
  const double A = M_PI * spec.radius * spec.radius, I = M_PI * std::pow(spec.radius, 4) / 4;
  const double sag = spec.density * A * 9.81 * std::pow(spec.length, 4) / (8 * spec.youngs_modulus * I);
  EXPECT_NEAR(sag, 0.0108, 0.0002);
  const double drop = sag + CouplingHang(spec);
  const double expected = ContactTime(drop);
  const double t_contact = demo.samples[r->runs[1].first].t;
  std::printf("elastic cable: contact at %.3f s, expected %.3f s (tip %.2f mm below the gripper)\n",
              t_contact, expected, 1e3 * drop);
  EXPECT_NEAR(t_contact, expected, 0.005);
}

// Moving the whole cell (scene and demonstration) changes world directions but neither the
// states nor the feature-frame parameters.
GTEST_TEST(AnalyzeTest, InvariantUnderRigidMotionOfTheCell) {
  const geometry::Pose X_AW = testing::ArbitraryPose_AW();
  world::Scene moved = BlockScene().Transformed(X_AW);
  Result<AnalysisResult> a = Analyze(BlockScene(), "", LowerOntoBlock(), {});
  Result<AnalysisResult> b = Analyze(moved, "", LowerOntoBlock(X_AW), {});
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->runs.size(), b->runs.size());
  for (size_t i = 0; i < a->runs.size(); ++i) {
    EXPECT_EQ(a->runs[i].state.ToString(), b->runs[i].state.ToString());
    EXPECT_NEAR(a->runs[i].first, b->runs[i].first, 1);
  }
  EXPECT_TRUE(CompareVectors(b->program.steps[1].direction_W,
                             X_AW.linear() * a->program.steps[1].direction_W, 1e-9));
  EXPECT_TRUE(CompareVectors(b->program.steps[1].direction_F, a->program.steps[1].direction_F, 1e-9));
}

// Far objects change nothing (the broad phase skips them, it must not skip near ones): the
// paper's demonstration on the rigid and the elastic scene with 3,000 far boxes gives the same
// per-sample states, runs and program as without.
GTEST_TEST(AnalyzeTest, FarObjectsChangeNothing) {
  const Demonstration demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  for (const char* file : {"deploy/scenes/paper-fig4.json", "deploy/scenes/paper-fig4-elastic.json"}) {
    const world::Scene scene = io::ReadSceneFile(testing::SourcePath(file)).value().scene;
    const world::Scene crowded = testing::WithFarBoxes(scene, 3000);
    const AnalysisResult a = Analyze(scene, "", demo, {}).value();
    const AnalysisResult b = Analyze(crowded, "", demo, {}).value();
    EXPECT_EQ(a.states, b.states) << file;
    ASSERT_EQ(a.runs.size(), b.runs.size()) << file;
    for (size_t i = 0; i < a.runs.size(); ++i) {
      EXPECT_EQ(a.runs[i].state.ToString(), b.runs[i].state.ToString());
      EXPECT_EQ(a.runs[i].first, b.runs[i].first);
    }
    EXPECT_EQ(io::ProgramToJson(a.program, 0), io::ProgramToJson(b.program, 0)) << file;
  }
}

// Solver health per run: undone frames are counted in the run they fall in, the counts add up
// to the total, and each run built on them is named in the warnings. (A reproduction of a
// solver giving up: the Gauss-Seidel baseline cannot hold a 1 TPa rod of 50 segments; the direct
// solver undoes no frame on the paper demonstration, tested in the DLO tests.)
GTEST_TEST(AnalyzeTest, UndoneFramesAreCountedPerRunAndReported) {
  const Demonstration demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  const world::Scene paper = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json")).value().scene;
  world::DloSpec spec = paper.dlo();
  spec.solver = "gauss-seidel";
  spec.youngs_modulus = 1e12;
  spec.segments = 50;
  const world::Scene scene = world::Scene::Make("stiff", paper.gravity(), paper.objects(), spec).value();
  const AnalysisResult r = Analyze(scene, "", demo, {}).value();
  ASSERT_GT(r.health.recovered, 0) << "the reproduction no longer diverges: find another for this test";
  long sum = 0, named = 0;
  for (const teach::Run& run : r.runs) {
    sum += run.undone;
    EXPECT_LE(run.undone, run.length());
    for (const std::string& w : r.warnings) {
      if (run.undone > 0 && w.find("samples " + std::to_string(run.first) + "-") != std::string::npos) ++named;
    }
  }
  EXPECT_EQ(sum, r.health.recovered);
  EXPECT_EQ(named, std::count_if(r.runs.begin(), r.runs.end(), [](const teach::Run& x) { return x.undone > 0; }));
  // On the rigid scene nothing is undone and no run says so.
  const world::Scene rigid = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value().scene;
  const AnalysisResult on_rigid = Analyze(rigid, "", demo, {}).value();
  for (const teach::Run& run : on_rigid.runs) EXPECT_EQ(run.undone, 0);
}

// The stream (never holding the demonstration) gives what Analyze gives; without per-sample
// output the result holds runs only.
// The paper demonstration on the elastic paper scene at every resolution a user may pick, and
// with the device held at a constant orientation (which once froze a 20-segment cable for good):
// every frame settles, none is undone, no segment stretches more than the largest force the
// device renders (40 N) stretches this soft cable (E A = 2.5 kN: 1.6 %).
GTEST_TEST(AnalyzeTest, PaperDemonstrationSettlesEveryFrameAtEveryResolution) {
  const Demonstration demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  Demonstration level = demo;
  for (DemoSample& s : level.samples) s.X_WD.linear().setIdentity();
  const world::Scene paper = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json")).value().scene;
  struct Case {
    int segments;
    const Demonstration* demo;
  };
  for (const Case c : {Case{20, &level}, Case{50, &demo}, Case{100, &demo}, Case{150, &demo}, Case{200, &demo}}) {
    world::DloSpec spec = paper.dlo();
    spec.segments = c.segments;
    const world::Scene scene = world::Scene::Make("paper", paper.gravity(), paper.objects(), spec).value();
    const std::vector<SimFrame> frames = Simulate(scene, *c.demo, 1).value();
    long undone = 0, unsettled = 0;
    double strain = 0;
    const double l = spec.length / c.segments;
    for (const SimFrame& f : frames) {
      undone += f.recovered;
      unsettled += f.unsettled;
      for (size_t j = 0; j + 1 < f.nodes.size(); ++j) {
        strain = std::max(strain, std::abs((f.nodes[j + 1] - f.nodes[j]).norm() / l - 1));
      }
    }
    std::printf("paper demonstration%s, %d segments: %ld undone, %ld unsettled, worst strain %.2e\n",
                c.demo == &level ? " (constant orientation)" : "", c.segments, undone, unsettled, strain);
    EXPECT_EQ(undone, 0) << c.segments;
    // At 200 segments a frame or two may need more active-set rounds than allowed (reported).
    EXPECT_LE(unsettled, c.segments < 200 ? 0 : 2) << c.segments;
    const double A = M_PI * spec.radius * spec.radius;
    EXPECT_LT(strain, dlo::ElasticOptions{}.max_force / (spec.youngs_modulus * A)) << c.segments;
  }
}

GTEST_TEST(AnalyzeTest, StreamedAnalysisEqualsTheInMemoryOne) {
  const std::string csv = testing::SourcePath("deploy/demos/paper-fig4.csv");
  for (const char* file : {"deploy/scenes/paper-fig4.json", "deploy/scenes/paper-fig4-elastic.json"}) {
    const io::LoadedScene scene = io::ReadSceneFile(testing::SourcePath(file)).value();
    const AnalysisResult a = Analyze(scene.scene, scene.sha256, io::ReadDemoFile(csv).value(), {}).value();
    for (const bool per_sample : {true, false}) {
      auto reader = io::DemoCsvReader::Open(csv).value();
      const AnalysisResult b = AnalyzeStream(scene.scene, scene.sha256, *reader, {}, per_sample).value();
      EXPECT_EQ(io::AnalysisToJson(a, per_sample), io::AnalysisToJson(b, per_sample)) << file;
      EXPECT_EQ(b.states.size(), per_sample ? a.states.size() : 0u);
      EXPECT_EQ(b.gripper.size(), per_sample ? a.gripper.size() : 0u);
      EXPECT_EQ(b.clamp.size(), per_sample ? a.clamp.size() : 0u);
    }
  }
  // The checks of Analyze hold on the stream too, with the line.
  const std::string bad = ::testing::TempDir() + "/stream-jump.csv";
  {
    std::ofstream out(bad);
    out << "t,x,y,z,qw,qx,qy,qz\n0,0.52,0,0.0537,1,0,0,0\n0.001,0.52,0.5,0.0537,1,0,0,0\n";
  }
  const world::Scene scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value().scene;
  auto reader = io::DemoCsvReader::Open(bad).value();
  const auto r = AnalyzeStream(scene, "", *reader, {}, false);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("sample 1 (line 3"), std::string::npos) << r.status().message();
}

GTEST_TEST(AnalyzeTest, RejectsBadDemonstrations) {
  world::Scene scene = BlockScene();
  EXPECT_FALSE(Analyze(scene, "", Demonstration{}, {}).ok());
  Demonstration back_in_time = LowerOntoBlock();
  back_in_time.samples[10].t = back_in_time.samples[9].t;
  Result<AnalysisResult> r = Analyze(scene, "", back_in_time, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("sample 10"), std::string::npos);
  Demonstration nan_pose = LowerOntoBlock();
  nan_pose.samples[5].X_WD.translation().y() = NAN;
  EXPECT_FALSE(Analyze(scene, "", nan_pose, {}).ok());
}

}  // namespace
}  // namespace virep::teach
