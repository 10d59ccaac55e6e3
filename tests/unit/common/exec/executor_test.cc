// The simulated on-line phase: the paper program reaches every demonstrated state on the
// rigid RLO; with the object of a transition removed the failure routine runs and the report
// says so; executions and perturbations are deterministic per seed; a perturbation moves
// composed objects as one.
#include "common/exec/executor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "common/exec/cell.h"
#include "common/io/demo_csv.h"
#include "common/program/emit.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "tests/utilities/paper_demo.h"
#include "tests/utilities/scenes.h"

namespace virep::exec {
namespace {

struct Paper {
  io::LoadedScene scene;
  teach::Demonstration demo;
  program::Program program;
};

const Paper& PaperRigid() {
  static const Paper p = [] {
    Paper out{io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value(),
              io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value(),
              {}};
    out.program = teach::Analyze(out.scene.scene, out.scene.sha256, out.demo, {}).value().program;
    return out;
  }();
  return p;
}

GTEST_TEST(ExecuteTest, PaperProgramReachesEveryDemonstratedState) {
  const Paper& p = PaperRigid();
  const ExecResult r = Execute(p.scene.scene, p.program, {}).value();
  ASSERT_EQ(r.skills.size(), p.program.steps.size());
  for (size_t i = 0; i < r.skills.size(); ++i) {
    const SkillReport& s = r.skills[i];
    EXPECT_EQ(s.outcome, Outcome::kOk) << i << " " << s.skill << ": reached " << s.reached;
    EXPECT_EQ(s.reached, p.program.steps[i].to_state) << i;
    EXPECT_TRUE(s.detected) << i;
    const program::Step& step = p.program.steps[i];
    if (step.detect.rule == "turn") {
      EXPECT_LT(s.signal, s.needed) << i;  // A turn completes under its force supervision.
    } else if (program::internal::Guarded(step)) {
      EXPECT_GT(s.signal, s.needed) << i;  // Detected by the rule, from the sensor.
      EXPECT_LE(s.travel, step.max_travel + 1e-9) << i;  // Never beyond the bound.
    }
  }
  EXPECT_TRUE(r.success) << r.failure;
  EXPECT_EQ(r.final_state, "V/F,1 & E/F,2 & E/F,5");
  EXPECT_TRUE(r.failure.empty());
  // A transfer in free space reads the payload-compensated sensor: no contact, nothing but noise.
  EXPECT_LT(r.skills[1].peak_force, 0.5);
}

// The front post (object 4) removed: the EstablishContact towards it finds nothing within its
// travel, retracts and retries, then aborts; the rest is skipped and the report says why.
// Each detection's feature L(a,b,c,d) (contact-states.md 5.5) has the rule's signs: a coming
// contact a kink from level to a stiff slope, a release a slope that levels off. After a
// transfer to the approach pose, 20 mm (d_app) before the demonstrated contact, the fitted
// onset lies there in the unperturbed cell (the contact was where the demonstration had it).
GTEST_TEST(ExecuteTest, EachDetectionsFeatureHasTheRulesSigns) {
  const Paper& p = PaperRigid();
  const ExecResult r = Execute(p.scene.scene, p.program, {}).value();
  int fitted = 0;
  for (size_t i = 0; i < r.skills.size(); ++i) {
    const program::Step& step = p.program.steps[i];
    const SkillReport& s = r.skills[i];
    if (step.detect.rule != "rise" && step.detect.rule != "unload") {
      EXPECT_FALSE(s.feature.ok) << i;
      continue;
    }
    ASSERT_TRUE(s.feature.ok) << i;
    ++fitted;
    EXPECT_TRUE(s.feature_signs) << i << ": " << s.feature.shape << " a " << s.feature.a << " b " << s.feature.b;
    EXPECT_LE(s.feature.lambda0, s.travel) << i;
    if (step.detect.rule == "unload") {
      EXPECT_GT(s.feature.a, 500.0) << i;  // N/m: a stiff contact unloads within a millimetre.
      continue;
    }
    EXPECT_GT(s.feature.b, 1000.0) << i;
    EXPECT_LT(std::abs(s.feature.a), 0.05 * s.feature.b) << i;
    if (p.program.steps[i - 1].skill == "TransferTo") {
      EXPECT_NEAR(s.feature.lambda0 + s.feature.d, 0.02, 1.5e-3) << i;
    }
  }
  EXPECT_EQ(fitted, 8);
}

GTEST_TEST(ExecuteTest, BlockedTransitionRunsTheFailureRoutineAndSaysSo) {
  const Paper& p = PaperRigid();
  const world::Scene s = testing::WithoutObject(p.scene.scene, 4, "no front post");
  const ExecResult r = Execute(s, p.program, {}).value();
  EXPECT_FALSE(r.success);
  ASSERT_GE(r.skills.size(), 3u);
  EXPECT_EQ(r.skills[2].outcome, Outcome::kNotDetected);
  EXPECT_EQ(r.skills[2].attempts, p.program.steps[2].on_fail.retries + 1);
  EXPECT_FALSE(r.skills[2].detected);
  for (size_t i = 3; i < r.skills.size(); ++i) EXPECT_EQ(r.skills[i].outcome, Outcome::kSkipped) << i;
  EXPECT_NE(r.failure.find("step 2 (EstablishContact): not_detected"), std::string::npos) << r.failure;
}

// A step's timeout ends its move where it is (a stalled robot): given 50 ms, the approach to
// the front post stops short of it, undetected, and the failure routine runs as for a missing
// post.
GTEST_TEST(ExecuteTest, AStepThatTimesOutStopsThereAndFails) {
  const Paper& p = PaperRigid();
  program::Program prog = p.program;
  ASSERT_GE(prog.steps.size(), 3u);
  ASSERT_EQ(Execute(p.scene.scene, prog, {}).value().skills[2].outcome, Outcome::kOk);
  prog.steps[2].timeout = 0.05;
  const ExecResult r = Execute(p.scene.scene, prog, {}).value();
  EXPECT_FALSE(r.success);
  ASSERT_GE(r.skills.size(), 3u);
  EXPECT_EQ(r.skills[2].outcome, Outcome::kNotDetected);
  EXPECT_FALSE(r.skills[2].detected);
  // At most 50 ms of travel at the step's speed, plus the braking.
  EXPECT_LT(r.skills[2].travel, prog.steps[2].speed * 0.05 + 0.01) << r.skills[2].travel;
}

// A sensed release waits for kUnloadFraction of its load to go, not just the threshold: a
// release is sensed only when that fraction is at least twice the threshold, so what it
// needed is at least that, and what it saw at least what it needed.
GTEST_TEST(ExecuteTest, ASensedReleaseWaitsForMostOfItsLoadToGo) {
  const Paper& p = PaperRigid();
  const ExecResult r = Execute(p.scene.scene, p.program, {}).value();
  int sensed = 0;
  for (size_t i = 0; i < r.skills.size(); ++i) {
    const program::Step& st = p.program.steps[i];
    if (st.detect.rule != "unload" || !r.skills[i].sensed) continue;
    ++sensed;
    EXPECT_GE(r.skills[i].needed, 2.0 * st.detect.threshold - 1e-12) << i;
    EXPECT_GE(r.skills[i].signal, r.skills[i].needed) << i;
  }
  EXPECT_GT(sensed, 0);
}

GTEST_TEST(ExecuteTest, RunsAndPerturbationsAreDeterministicPerSeed) {
  const Paper& p = PaperRigid();
  const world::Scene a = Perturb(p.scene.scene, {7, 0.005, 0.05}).value();
  const world::Scene b = Perturb(p.scene.scene, {7, 0.005, 0.05}).value();
  const world::Scene c = Perturb(p.scene.scene, {8, 0.005, 0.05}).value();
  ExecOptions o;
  o.seed = 7;
  const ExecResult ra = Execute(a, p.program, o).value(), rb = Execute(b, p.program, o).value();
  EXPECT_EQ(ra.success, rb.success);
  EXPECT_EQ(ra.time, rb.time);
  ASSERT_EQ(ra.skills.size(), rb.skills.size());
  for (size_t i = 0; i < ra.skills.size(); ++i) {
    EXPECT_EQ(ra.skills[i].travel, rb.skills[i].travel) << i;
    EXPECT_EQ(ra.skills[i].reached, rb.skills[i].reached) << i;
  }
  EXPECT_NE(a.objects()[6].shape.vertices()[0], c.objects()[6].shape.vertices()[0]);
}

// Each composed object moves as one rigid body, horizontally, within the bounds.
GTEST_TEST(ExecuteTest, PerturbationMovesComposedObjectsTogetherWithinBounds) {
  const world::Scene& s = PaperRigid().scene.scene;
  const double shift = 0.005, turn = 3 * M_PI / 180;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const world::Scene q = Perturb(s, {seed, shift, turn}).value();
    ASSERT_EQ(q.objects().size(), s.objects().size());
    for (size_t i = 0; i < s.objects().size(); ++i) {
      const auto& v0 = s.objects()[i].shape.vertices();
      const auto& v1 = q.objects()[i].shape.vertices();
      for (size_t k = 0; k < v0.size(); ++k) {
        EXPECT_NEAR(v1[k].z(), v0[k].z(), 1e-12);  // Horizontal only: nothing sinks or floats.
        // Shift and turn about the group's centre (parts of the hole plate: within 0.16 m).
        EXPECT_LE((v1[k] - v0[k]).norm(), std::sqrt(2.0) * shift + 0.2 * turn) << seed;
      }
    }
    // The four parts of the hole plate keep their relative placement.
    const Eigen::Vector3d d0 = s.objects()[2].shape.vertices()[0] - s.objects()[5].shape.vertices()[0];
    const Eigen::Vector3d d1 = q.objects()[2].shape.vertices()[0] - q.objects()[5].shape.vertices()[0];
    EXPECT_NEAR(d0.norm(), d1.norm(), 1e-12);
  }
  EXPECT_FALSE(Perturb(s, {1, -0.001, 0.0}).ok());
  EXPECT_FALSE(Perturb(s, {1, 0.001, 4.0}).ok());
}

GTEST_TEST(ExecuteTest, ReplayOfTheDemonstrationReachesItsFinalState) {
  const Paper& p = PaperRigid();
  const ExecResult r = ReplayPoses(p.scene.scene, p.demo, "V/F,1 & E/F,2 & E/F,5", {}).value();
  EXPECT_TRUE(r.success) << r.failure;
  const ExecResult wrong = ReplayPoses(p.scene.scene, p.demo, "N", {}).value();
  EXPECT_FALSE(wrong.success);
  EXPECT_NE(wrong.failure.find("expected N"), std::string::npos);
}

// The paper's claim, measured on 20 perturbed copies of its scene (objects up to 5 mm and 3
// degrees): the sensor-based program reaches the demonstrated final state (>= 95 %), a replay
// of the demonstrated device poses clearly less often.
GTEST_TEST(ExecuteTest, SkillProgramIsRobustWhereAPoseReplayIsNot) {
  const Paper& p = PaperRigid();
  int program_ok = 0, replay_ok = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const world::Scene s = Perturb(p.scene.scene, {seed, 0.005, 3 * M_PI / 180}).value();
    ExecOptions o;
    o.seed = seed;
    const ExecResult r = Execute(s, p.program, o).value();
    program_ok += r.success;
    EXPECT_TRUE(r.success) << "seed " << seed << ": " << r.failure;
    replay_ok += ReplayPoses(s, p.demo, "V/F,1 & E/F,2 & E/F,5", o).value().success;
  }
  EXPECT_GE(program_ok, 19);
  EXPECT_LE(replay_ok, 12);
  std::printf("perturbed paper scene, seeds 1-20: skill program %d/20, pose replay %d/20\n", program_ok, replay_ok);
}

GTEST_TEST(ExecuteTest, BadProgramsAndOptionsAreRefused) {
  const Paper& p = PaperRigid();
  program::Program bad = p.program;
  bad.steps[1].speed = 0;
  EXPECT_EQ(Execute(p.scene.scene, bad, {}).status().code(), StatusCode::kInvalidArgument);
  bad.steps.clear();
  EXPECT_EQ(Execute(p.scene.scene, bad, {}).status().code(), StatusCode::kInvalidArgument);
  ExecOptions o;
  o.max_time = -1;
  EXPECT_FALSE(Execute(p.scene.scene, p.program, o).ok());
}

}  // namespace
}  // namespace virep::exec

namespace virep::exec {
namespace {

const testing::TaughtPaper& Elastic() { return testing::TaughtOn("deploy/scenes/paper-fig4-elastic.json"); }

// The contact force at which a rise or unload stops: its threshold over alpha . delta, with the
// expected change delta = Sigma alpha / |Sigma alpha| (alpha is its matched filter).
double ForceThreshold(const program::Step& s) {
  const teach::SkillParams p;
  if (s.detect.rule == "turn") return s.detect.threshold;  // Turns read |F|.
  Eigen::Matrix<double, 6, 1> alpha, delta;
  for (int i = 0; i < 6; ++i) {
    alpha[i] = s.detect.alpha[static_cast<size_t>(i)];
    const double sigma = i < 3 ? p.sensor_force_noise : p.sensor_torque_noise / s.detect.lever_length;
    delta[i] = sigma * sigma * alpha[i];
  }
  return s.detect.threshold / alpha.dot(delta.normalized());
}

// The rules for a soft cable, against the physics: a coming contact's threshold is half the
// force the cable carries at that contact (it buckles along its chord at pi^2 EI / 4 L^2 =
// 0.62 N, and bends its end 5 degrees across it at 2 EI theta / L^2 = 0.044 N), never below the
// noise floor; a release goes on after its detection by the travel the demonstration needed
// from 80 % unloaded to released (the propped tip stays down until the cable's sag,
// w L^4 / 8 EI = 10.8 mm, is lifted), plus the clearance. The rigid RLO keeps 2 N and 2 mm.
GTEST_TEST(ExecuteElasticTest, SoftCableThresholdsAndReleaseTravelFollowItsPhysics) {
  const world::DloSpec& d = Elastic().scene.scene.dlo();
  const double EI = d.youngs_modulus * M_PI * std::pow(d.radius, 4) / 4;
  const double buckling = M_PI * M_PI * EI / (4 * d.length * d.length);
  const double across = 2 * EI * (5 * M_PI / 180) / (d.length * d.length);
  const double w = d.density * M_PI * d.radius * d.radius * 9.81;
  const double sag = w * std::pow(d.length, 4) / (8 * EI);
  EXPECT_NEAR(buckling, 0.62, 0.01);
  EXPECT_NEAR(sag, 0.0108, 0.0005);
  int releases = 0;
  for (const program::Step& s : Elastic().program.steps) {
    if (s.detect.rule == "rise" || s.detect.rule == "turn") {
      EXPECT_GE(ForceThreshold(s), 0.02 - 1e-9) << s.index;  // The noise floor.
      EXPECT_LT(ForceThreshold(s), 0.5 * buckling) << s.index;
      EXPECT_NE(s.detect.source.find("it carries at the contact"), std::string::npos) << s.detect.source;
    }
    if (s.to_state == "V/F,4") {  // The cable's end against the post, mostly across the cable.
      EXPECT_LT(ForceThreshold(s), 0.5 * across * 1.2) << s.index;
      EXPECT_GT(ForceThreshold(s), 0.5 * across * 0.9) << s.index;
    }
    if (s.detect.rule != "unload") continue;
    EXPECT_GE(s.detect.release_travel, program::kReleaseClearance) << s.index;
    EXPECT_LE(s.detect.release_travel, s.max_travel) << s.index;
    if (s.from_state == "E/F,7") {  // Lifted off the block along gravity: the sag.
      ++releases;
      EXPECT_GT(s.detect.release_travel, sag) << s.index;
      EXPECT_LT(s.detect.release_travel, 2 * sag + program::kReleaseClearance) << s.index;
    }
  }
  EXPECT_EQ(releases, 1);
  for (const program::Step& s : PaperRigid().program.steps) {
    if (s.detect.rule == "rise") {
      EXPECT_NEAR(ForceThreshold(s), 2.0, 1e-9) << s.index;
    }
    if (s.detect.rule == "unload") {
      EXPECT_EQ(s.detect.release_travel, program::kReleaseClearance) << s.index;
    }
  }
}

// The paper's program taught on the elastic cable executes: every skill reaches its state; the
// release from the post, which carries next to no load, goes its demonstrated travel unsensed
// and says so. Each rule is needed: with the rigid threshold (2 N) the cable bends away from
// the post and the contact is never detected; with the clearance alone the first release
// leaves the tip on the block; without confirming the last contact, the friction of the post
// and the block the cable slides past while lowered is taken for it.
GTEST_TEST(ExecuteElasticTest, ThePaperProgramExecutesOnTheSoftCable) {
  const ExecResult r = Execute(Elastic().scene.scene, Elastic().program, {}).value();
  EXPECT_TRUE(r.success) << r.failure;
  for (const SkillReport& s : r.skills) {
    EXPECT_EQ(s.outcome, Outcome::kOk) << s.step << " " << s.skill << ": reached " << s.reached;
    EXPECT_EQ(s.sensed, s.step != 4) << s.step;
  }
  program::Program rigid_threshold = Elastic().program;
  rigid_threshold.steps[2].detect.threshold = 2.0;
  const ExecResult t = Execute(Elastic().scene.scene, rigid_threshold, {}).value();
  ASSERT_GE(t.skills.size(), 3u);
  EXPECT_EQ(t.skills[2].outcome, Outcome::kNotDetected);
  program::Program clearance_only = Elastic().program;
  clearance_only.steps[0].detect.release_travel = program::kReleaseClearance;
  const ExecResult c = Execute(Elastic().scene.scene, clearance_only, {}).value();
  EXPECT_EQ(c.skills[0].outcome, Outcome::kWrongState);
  EXPECT_EQ(c.skills[0].reached, "E/F,7");
  program::Program unconfirmed = Elastic().program;
  std::vector<int> confirmed;
  for (program::Step& s : unconfirmed.steps) {
    if (s.detect.confirm_travel > 0) confirmed.push_back(s.index);
    s.detect.confirm_travel = 0;
  }
  EXPECT_EQ(confirmed, (std::vector<int>{7, 8}));  // The two contacts that come while others are kept.
  // Every robot target implements the rules (their parameters: EmitTest).
  for (program::Target target : {program::Target::kUrscript, program::Target::kRapid, program::Target::kRapidFc,
                                 program::Target::kKrl}) {
    EXPECT_TRUE(program::Emit(Elastic().program, target, {"elastic", 1, "paper-fig4.csv", ""}).ok()) << program::TargetName(target);
  }
  // In trial 7 of the robustness study (objects moved up to 5 mm and 3 degrees, sensor seed 7),
  // the kept contact's friction stops the unconfirmed move before the coming contact is made.
  const world::Scene moved = Perturb(Elastic().scene.scene, {7, 0.005, 3 * M_PI / 180}).value();
  ExecOptions trial7;
  trial7.seed = 7;
  EXPECT_TRUE(Execute(moved, Elastic().program, trial7).value().success);
  const ExecResult u = Execute(moved, unconfirmed, trial7).value();
  EXPECT_FALSE(u.success);
  const auto failed = std::find_if(u.skills.begin(), u.skills.end(), [](const SkillReport& s) { return s.outcome != Outcome::kOk; });
  ASSERT_NE(failed, u.skills.end());
  EXPECT_TRUE(failed->step == 7 || failed->step == 8) << failed->step;
  EXPECT_EQ(failed->outcome, Outcome::kWrongState) << failed->step << " reached " << failed->reached;
}

// The sensor zeroed at rest in free space reads the contacts only: its bias (0.05 N per axis)
// and the payload compensation's residual of a sagging cable are as large as a soft cable's
// contact forces, so the executor zeroes it after each transfer, as vr_transfer does.
GTEST_TEST(SimCellTest, ZeroingAtRestInFreeSpaceLeavesOnlyTheNoise) {
  auto cell = SimCell::Create(Elastic().scene.scene, {}).value();
  geometry::Pose X = cell->pose();
  for (int i = 0; i < 500; ++i) {  // 50 mm up, off the block, at 0.1 m/s.
    X.translation().z() += 1e-4;
    cell->Tick(X);
  }
  cell->Hold(1.0);
  ASSERT_EQ(cell->State(), "N");
  const double before = cell->Average().head<3>().norm();
  cell->ZeroSensor();
  cell->Hold(0.05);
  const double after = cell->Average().head<3>().norm();
  EXPECT_GT(before, 0.02);  // The bias of this run and the sagging cable's residual.
  EXPECT_LT(after, 0.015);  // 4 sigma of an 8-sample average of 0.01 N noise, three axes.
  cell->Hold(0.5);
  EXPECT_LT(cell->Average().head<3>().norm(), 0.015);  // It stays zeroed.
}

// The paper's claim on the soft cable: over perturbed cells the skill program reaches the final
// state far more often than a replay of the demonstrated poses (measured: 99 % vs 6 % on seeds
// 1-100 with `virep execute --study 100`; 83 % while the turn's end was adapted to the biased,
// unzeroed force of the cable's end and went on by the fixed 4 degrees, which pressed the
// cable onto the coplanar next post).
GTEST_TEST(ExecuteElasticTest, SkillProgramIsMoreRobustThanAPoseReplayOnTheSoftCable) {
  const teach::Demonstration demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  int program_ok = 0, replay_ok = 0;
  const int n = 10;
  for (int seed = 1; seed <= n; ++seed) {
    const world::Scene s = Perturb(Elastic().scene.scene, {static_cast<std::uint64_t>(seed), 0.005, 3 * M_PI / 180}).value();
    program_ok += Execute(s, Elastic().program, {}).value().success;
    replay_ok += ReplayPoses(s, demo, Elastic().program.steps.back().to_state, {}).value().success;
  }
  std::printf("perturbed elastic paper scene, seeds 1-%d: skill program %d/%d, pose replay %d/%d\n", n, program_ok, n, replay_ok, n);
  EXPECT_GE(program_ok, 9);
  EXPECT_GE(program_ok, 2 * replay_ok);
}

}  // namespace
}  // namespace virep::exec
