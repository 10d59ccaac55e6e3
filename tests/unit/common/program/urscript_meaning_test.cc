// What the generated URScript means: the file, run by a simulated UR controller (the subset the
// emitter writes, tests/tools/urscript) on the simulated cell, reaches per skill what the
// executor's run of the IR reaches; with the object of a transition removed its failure
// routine retracts, retries and aborts at the same step. And the simulated controller itself:
// arithmetic, scoping, threads interleaved by cycle, halt, errors that name the line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "common/exec/cell.h"
#include "common/exec/executor.h"
#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/program/emit.h"
#include "common/teach/pipeline.h"
#include "tests/tools/urscript/urscript_sim.h"
#include "tests/utilities/paper_demo.h"
#include "tests/utilities/scenes.h"

namespace virep::testing {
namespace {

const TaughtPaper& PaperRigid() { return TaughtOn("deploy/scenes/paper-fig4.json"); }

std::string Urscript(const program::Program& p) {
  return program::Emit(p, program::Target::kUrscript, {"paper", 1, "paper-fig4.csv", ""}).value().files[0].text;
}

// The script on a fresh cell, the DLO at rest in the gripper first (as the executor starts).
UrRun RunOn(const world::Scene& scene, const std::string& script, const exec::ExecOptions& o = {}) {
  auto cell = exec::SimCell::Create(scene, o).value();
  cell->Hold(o.initial_settle);
  return RunUrscript(script, cell.get()).value();
}

std::string Script(const std::string& body) {
  auto cell = exec::SimCell::Create(PaperRigid().scene.scene, {}).value();
  Result<UrRun> r = RunUrscript("def t():\n" + body + "end\n", cell.get());
  if (!r.ok()) return "error: " + r.status().message();
  std::string out;
  for (const std::string& m : r->messages) out += m + ";";
  return out + (r->halted ? "halted" : (r->completed ? "done" : "stopped"));
}

GTEST_TEST(UrscriptSimTest, ExpressionsScopesAndControlFlow) {
  EXPECT_EQ(Script("  textmsg(str_cat(\"x=\", 1 + 2 * 3 - 4 / 2))\n"), "x=5;done");
  EXPECT_EQ(Script("  global g = 1\n  def f(a):\n    g = g + a\n    local g2 = 7\n    return g2\n  end\n"
                "  local r = f(2)\n  textmsg(str_cat(g, r))\n"),
            "37;done");
  EXPECT_EQ(Script("  local i = 0\n  while i < 3:\n    i = i + 1\n  end\n  if i == 2:\n    textmsg(\"two\")\n"
                "  elif i == 3 and not False:\n    textmsg(\"three\")\n  else:\n    textmsg(\"?\")\n  end\n"),
            "three;done");
  // p[...] composes as a pose: a quarter turn about z maps x to y.
  EXPECT_EQ(Script("  local q = pose_trans(p[0, 0, 0, 0, 0, 1.5707963267948966], p[1, 0, 0, 0, 0, 0])\n"
                "  if norm([q[0], q[1] - 1, q[2]]) < 1e-12:\n    textmsg(\"ok\")\n  end\n"),
            "ok;done");
  EXPECT_EQ(Script("  halt\n  textmsg(\"after\")\n"), "halted");
}

GTEST_TEST(UrscriptSimTest, ThreadsInterleaveByCycleAndHaltStopsEveryThread) {
  // The thread counts cycles while the main thread waits 5 of them; then halt from the thread.
  const std::string script =
      "  global n = 0\n  global on = True\n  thread count():\n    while on:\n      n = n + 1\n      sync()\n    end\n  end\n"
      "  local th = run count()\n  sync()\n  sync()\n  sync()\n  sync()\n  sync()\n  on = False\n  join th\n"
      "  textmsg(str_cat(\"n=\", n))\n";
  EXPECT_EQ(Script(script), "n=5;done");
  const std::string halting = "  thread stopper():\n    sync()\n    textmsg(\"stop\")\n    halt\n  end\n"
                              "  local th = run stopper()\n  while True:\n    sync()\n  end\n";
  EXPECT_EQ(Script(halting), "stop;halted");
}

GTEST_TEST(UrscriptSimTest, ErrorsNameTheLine) {
  EXPECT_EQ(Script("  textmsg(nope)\n"), "error: line 2: unknown name 'nope'");
  EXPECT_EQ(Script("  explode()\n"), "error: line 2: unknown function 'explode'");
  EXPECT_EQ(Script("  movel(p[0, 0, 0, 0, 0, 0], a=1, speed=2)\n"), "error: line 2: movel has no argument 'speed'");
  EXPECT_EQ(Script("  if 1:\n    halt\n  end\n"), "error: line 2: a condition must be a boolean, not a number");
  EXPECT_EQ(Script("  local x = [1, 2]\n  textmsg(str_cat(x[2], \"\"))\n"), "error: line 3: index out of range");
  EXPECT_EQ(Script("  while True:\n  end\n").substr(0, 21), "error: line 2: a loop");
  EXPECT_EQ(Script("  x = (1 + \n"), "error: line 2: unexpected '\n'");
  EXPECT_EQ(Script("  if True:\n    halt\n"), "error: line 5: missing 'end'");
}

// The meaning of the generated file: every skill reaches the state the executor's run of the IR
// reaches, in the same order, and the program completes.
GTEST_TEST(UrscriptMeaningTest, PaperProgramReachesWhatTheExecutorReachesSkillBySkill) {
  const TaughtPaper& p = PaperRigid();
  const exec::ExecResult ir = exec::Execute(p.scene.scene, p.program, {}).value();
  ASSERT_TRUE(ir.success) << ir.failure;
  const UrRun ur = RunOn(p.scene.scene, Urscript(p.program));
  for (const std::string& m : ur.messages) std::printf("  textmsg: %s\n", m.c_str());
  EXPECT_TRUE(ur.completed);
  EXPECT_FALSE(ur.halted);
  ASSERT_EQ(ur.steps.size(), ir.skills.size());
  for (size_t i = 0; i < ur.steps.size(); ++i) {
    const UrStepCall& c = ur.steps[i];
    EXPECT_TRUE(c.returned) << c.name;
    EXPECT_EQ(c.name, "step " + std::to_string(ir.skills[i].step) + " " + ir.skills[i].skill);
    EXPECT_EQ(c.state, ir.skills[i].reached) << c.name << " (the executor reached " << ir.skills[i].reached << ")";
    if (c.function != "vr_transfer") {
      EXPECT_TRUE(c.result) << c.name;
    }
    std::printf("%-28s %-12s ur %-26s %6.3f s  ir %-26s %6.3f s\n", c.name.c_str(), c.function.c_str(), c.state.c_str(),
                c.ended - c.started, ir.skills[i].reached.c_str(), ir.skills[i].time);
  }
}

// The cell set up again (objects shifted up to 5 mm and turned up to 3 degrees, the study's
// perturbation): the file and the IR run reach the same states skill by skill and succeed or
// fail together.
GTEST_TEST(UrscriptMeaningTest, PerturbedCellsGiveTheFileAndTheIrTheSameOutcome) {
  const TaughtPaper& p = PaperRigid();
  const std::string script = Urscript(p.program);
  int succeeded = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const world::Scene s = exec::Perturb(p.scene.scene, {seed, 0.005, 3.0 * M_PI / 180.0}).value();
    const exec::ExecResult ir = exec::Execute(s, p.program, {}).value();
    const UrRun ur = RunOn(s, script);
    EXPECT_EQ(ur.completed, ir.success) << "seed " << seed << ": " << ir.failure;
    succeeded += ir.success;
    for (size_t i = 0; i < ur.steps.size() && i < ir.skills.size(); ++i) {
      if (!ur.steps[i].returned || ir.skills[i].outcome == exec::Outcome::kSkipped) break;
      EXPECT_EQ(ur.steps[i].state, ir.skills[i].reached) << "seed " << seed << ", " << ur.steps[i].name;
    }
  }
  EXPECT_GE(succeeded, 5);  // The study's figure on the paper scene (>= 95 %), on these seeds.
}

// On the elastic cable too the file reaches per skill what the IR run reaches (the learned
// release travels, the thresholds within what the cable carries, the unsensed release).
GTEST_TEST(UrscriptMeaningTest, OnTheElasticCableTheFileReachesWhatTheIrRunReaches) {
  const TaughtPaper& elastic = TaughtOn("deploy/scenes/paper-fig4-elastic.json");
  const exec::ExecResult ir = exec::Execute(elastic.scene.scene, elastic.program, {}).value();
  ASSERT_TRUE(ir.success) << ir.failure;
  const UrRun ur = RunOn(elastic.scene.scene, Urscript(elastic.program));
  EXPECT_TRUE(ur.completed);
  ASSERT_EQ(ur.steps.size(), ir.skills.size());
  for (size_t i = 0; i < ur.steps.size(); ++i) {
    EXPECT_TRUE(ur.steps[i].returned) << i;
    EXPECT_EQ(ur.steps[i].state, ir.skills[i].reached) << ur.steps[i].name;
  }
  int unsensed = 0;
  for (const std::string& m : ur.messages) unsensed += m.find("too little load to sense") != std::string::npos;
  EXPECT_EQ(unsensed, 1);
}

// The front post removed: the file's failure routine retracts and retries as often as the IR
// says, then aborts at the step where the executor failed, naming it.
GTEST_TEST(UrscriptMeaningTest, BlockedTransitionAbortsAtTheSameStepAfterTheRetries) {
  const TaughtPaper& p = PaperRigid();
  const world::Scene s = WithoutObject(p.scene.scene, 4, "no front post");
  const exec::ExecResult ir = exec::Execute(s, p.program, {}).value();
  ASSERT_FALSE(ir.success);
  const UrRun ur = RunOn(s, Urscript(p.program));
  EXPECT_TRUE(ur.halted);
  EXPECT_FALSE(ur.completed);
  size_t failed = 0;
  while (failed < ir.skills.size() && ir.skills[failed].outcome == exec::Outcome::kOk) ++failed;
  ASSERT_EQ(ur.steps.size(), failed + 1);
  EXPECT_FALSE(ur.steps.back().returned);
  int retracts = 0;
  for (const std::string& m : ur.messages) retracts += m.find("transition not detected, retracting") != std::string::npos;
  EXPECT_EQ(retracts, ir.skills[failed].attempts);
  const std::string abort = "step " + std::to_string(ir.skills[failed].step) + " " + ir.skills[failed].skill +
                            ": the expected transition was not detected";
  ASSERT_FALSE(ur.messages.empty());
  EXPECT_EQ(ur.messages.back(), "popup: " + abort);
}

}  // namespace
}  // namespace virep::testing

namespace virep::testing {
namespace {
// For developing the emitter: VIREP_UR_SCRIPT=FILE runs that file on the paper scene (or
// VIREP_UR_SCENE) and prints what it said (--gtest_also_run_disabled_tests).
GTEST_TEST(UrscriptMeaningTest, DISABLED_RunAFile) {
  const char* file = std::getenv("VIREP_UR_SCRIPT");
  ASSERT_NE(file, nullptr);
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const char* scene = std::getenv("VIREP_UR_SCENE");
  const UrRun ur = scene ? RunOn(io::ReadSceneFile(scene).value().scene, text) : RunOn(PaperRigid().scene.scene, text);
  for (const std::string& m : ur.messages) std::printf("%s\n", m.c_str());
  for (const UrStepCall& c : ur.steps) std::printf("%s -> %s (%s)\n", c.name.c_str(), c.state.c_str(), c.returned ? "returned" : "stopped");
}
}  // namespace
}  // namespace virep::testing
