#include "common/teach/skills.h"

#include <cmath>

#include <Eigen/Core>

#include <gtest/gtest.h>

#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "tests/utilities/paper_demo.h"

namespace virep::teach {
namespace {

using C = contact::ContactClass;

ContactChange Ch(std::optional<C> before, std::optional<C> after, int object = 4) {
  const auto key = [&](std::optional<C> c) -> std::optional<contact::ContactKey> {
    if (!c) return std::nullopt;
    return contact::ContactKey{*c, object, contact::IsVertexClass(*c) ? contact::DloFeature::kV1 : contact::DloFeature::kE, -1};
  };
  return {object, key(before), key(after)};
}

// first_step: how many changes belong to the first step (the rest to the second).
Transition T(std::vector<ContactChange> changes, size_t first_step = 0) {
  Transition t;
  t.first_step_changes = first_step ? first_step : changes.size();
  t.changes = std::move(changes);
  return t;
}

const std::optional<C> N = std::nullopt;

GTEST_TEST(SkillForTest, TwoStateTransitions) {
  EXPECT_EQ(SkillFor(T({Ch(N, C::kVF)})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(N, C::kEF)})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(N, C::kEE2)})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, N)})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, N)})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, N)})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kEF)})), "LayDown");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, C::kVF)})), "LiftUp");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, C::kEE2)})), "MoveToEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kEF)})), "LayDown");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kEE1)})), "ChangeContact");
  EXPECT_EQ(SkillFor(T({})), "TransferTo");
}

GTEST_TEST(SkillForTest, ThreeStateTransitions) {
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kVE), Ch(C::kVE, N)}, 1)), "MoveToEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kVE), Ch(C::kVE, C::kVF)}, 1)), "MoveAroundEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kVE), Ch(C::kVE, C::kEE2)}, 1)), "DrawOverEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kVE), Ch(C::kVE, N)}, 1)), "PullOffEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kVE), Ch(C::kVE, C::kVF)}, 1)), "PullOffEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kEV), Ch(C::kEV, C::kEE2)}, 1)), "SlideAlongEdge");
  EXPECT_EQ(SkillFor(T({Ch(C::kEE2, C::kEV), Ch(C::kEV, N)}, 1)), "SlideAlongEdge");
  EXPECT_EQ(SkillFor(T({Ch(N, C::kVE), Ch(C::kVE, C::kVF)}, 1)), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, C::kEE1), Ch(C::kEE1, N)}, 1)), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, C::kEE1), Ch(C::kEE1, C::kEF)}, 1)), "ChangeContact");
}

// A group event: both parts touched (or left) at once is one EstablishContact (ReleaseContact).
GTEST_TEST(SkillForTest, GroupEvents) {
  EXPECT_EQ(SkillFor(T({Ch(N, C::kEF, 3), Ch(N, C::kEF, 4)})), "EstablishContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, N, 3), Ch(C::kEF, N, 4)})), "ReleaseContact");
  EXPECT_EQ(SkillFor(T({Ch(C::kEF, N, 3), Ch(N, C::kEF, 4)})), "ChangeContact");
  // One part laid down as the other lifts is a change, not the first part's skill.
  EXPECT_EQ(SkillFor(T({Ch(C::kVF, C::kEF, 3), Ch(C::kEF, C::kVF, 4)})), "ChangeContact");
}

program::Program PaperProgram(const PipelineParams& params) {
  const io::LoadedScene scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json")).value();
  const Demonstration demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  return Analyze(scene.scene, "", demo, params).value().program;
}

// A timeout means the motion stalled, never that it was slow: every step may take twice its
// travel at its speed plus the settling time, which follows the parameter.
GTEST_TEST(SkillParamsTest, TimeoutsAreTwiceTheTravelTimePlusTheSettlingTime) {
  for (double settle : {1.0, 0.25}) {
    PipelineParams params;
    params.skill.settle_time = settle;
    const program::Program prog = PaperProgram(params);
    ASSERT_FALSE(prog.steps.empty());
    for (const program::Step& st : prog.steps) {
      ASSERT_GT(st.speed, 0.0) << st.skill;
      EXPECT_NEAR(st.timeout, 2.0 * st.max_travel / st.speed + settle, 1e-12) << st.skill;
    }
  }
}

// alpha is the matched filter of the expected wrench change against the sensor's noise: with a
// noise that is the same on every component of w = (F, M / ell) it is the unit change itself
// (the threshold unchanged); with the default sensor (0.01 N, 0.001 N m: 0.005 N on M / ell)
// the torque components weigh (0.01 / 0.005)^2 = 4 times more, the signal-to-noise ratio of the
// expected change is the largest any alpha gives, and the threshold is scaled by alpha . delta
// so the move stops at the same contact force.
GTEST_TEST(SkillParamsTest, AlphaIsTheMatchedFilterOfTheExpectedChange) {
  PipelineParams isotropic;
  isotropic.skill.sensor_torque_noise = isotropic.skill.sensor_force_noise * 0.2;  // ell = 0.2 m
  const program::Program plain = PaperProgram(isotropic), matched = PaperProgram({});
  ASSERT_EQ(plain.steps.size(), matched.steps.size());
  const Eigen::Matrix<double, 6, 1> var = (Eigen::Matrix<double, 6, 1>() << 1e-4, 1e-4, 1e-4, 2.5e-5, 2.5e-5, 2.5e-5).finished();
  const auto snr = [&](const Eigen::Matrix<double, 6, 1>& a, const Eigen::Matrix<double, 6, 1>& d) {
    return a.dot(d) / std::sqrt(a.cwiseProduct(a).dot(var));
  };
  int checked = 0;
  for (size_t i = 0; i < plain.steps.size(); ++i) {
    const program::DetectSpec &p = plain.steps[i].detect, &m = matched.steps[i].detect;
    if (p.rule != "rise" && p.rule != "unload") {
      EXPECT_EQ(p.alpha, m.alpha) << i;  // Turns and transfers read |F|.
      continue;
    }
    Eigen::Matrix<double, 6, 1> delta, alpha;
    for (int k = 0; k < 6; ++k) {
      delta[k] = p.alpha[static_cast<size_t>(k)];
      alpha[k] = m.alpha[static_cast<size_t>(k)];
    }
    EXPECT_NEAR(delta.norm(), 1.0, 1e-9) << i;
    EXPECT_NEAR((alpha - delta.cwiseQuotient(var).normalized()).norm(), 0.0, 1e-9) << i;
    EXPECT_NEAR(m.threshold, p.threshold * alpha.dot(delta), 1e-9) << i;
    EXPECT_GE(snr(alpha, delta), snr(delta, delta) - 1e-12) << i;
    for (int k = 0; k < 6; ++k) {  // No nearby alpha does better.
      Eigen::Matrix<double, 6, 1> other = alpha;
      other[k] += 0.05;
      EXPECT_LT(snr(other.normalized(), delta), snr(alpha, delta) + 1e-12) << i << " " << k;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 8);
}

// The LayDown's turn margin of the paper's program under the given parameters.
double PaperTurnMargin(const PipelineParams& params) {
  for (const program::Step& s : PaperProgram(params).steps) {
    if (s.skill == "LayDown") return s.turn_margin;
  }
  ADD_FAILURE() << "no LayDown";
  return 0;
}

// A turn goes on beyond the demonstrated transition as far as the demonstration turned on in
// the new state: the paper's operator turned 3.12 degrees on inside E/F,4 (device quaternions
// of samples 4975 and 5100 of the shipped demonstration; the gripper follows within 0.2
// degrees), within the bounds of the parameters.
GTEST_TEST(SkillParamsTest, ATurnGoesOnAsFarAsTheDemonstrationTurnedInTheNewState) {
  constexpr double kDeg = M_PI / 180.0;
  EXPECT_NEAR(PaperTurnMargin({}) / kDeg, 3.12, 0.2);
  PipelineParams at_least;
  at_least.skill.min_turn_margin = 5.0 * kDeg;
  at_least.skill.max_turn_margin = 8.0 * kDeg;
  EXPECT_NEAR(PaperTurnMargin(at_least) / kDeg, 5.0, 1e-9);
  PipelineParams at_most;
  at_most.skill.min_turn_margin = 0.5 * kDeg;
  at_most.skill.max_turn_margin = 1.0 * kDeg;
  EXPECT_NEAR(PaperTurnMargin(at_most) / kDeg, 1.0, 1e-9);
}

}  // namespace
}  // namespace virep::teach
