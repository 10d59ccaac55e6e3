// The robot-code emitters: golden files (the paper program and a program with every skill)
// freeze the text; the structural rules below hold for any program (blocks balanced,
// variables declared, every guarded move bounded by the IR's travel, threshold and timeout,
// one call per step, a complete header in every file).
#include "common/program/emit.h"

// GCC 12 reports maybe-uninitialized inside <regex> (a std::function in its NFA) when built
// with the sanitizers, a false positive in the library; silenced for this file only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "common/io/analysis_json.h"
#include "common/io/demo_csv.h"
#include "common/io/file.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "tests/utilities/paper_demo.h"

namespace virep::program {
namespace {

Program Taught(const std::string& scene_name) {
  const auto scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/" + scene_name + ".json")).value();
  const auto demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  Program prog = teach::Analyze(scene.scene, scene.sha256, demo, {}).value().program;
  // Golden files do not depend on where the checkout is.
  prog.name = scene_name + " / deploy/demos/paper-fig4.csv";
  prog.provenance.demonstration = "deploy/demos/paper-fig4.csv";
  return prog;
}

const Program& PaperProgram() {
  static const Program p = Taught("paper-fig4");
  return p;
}

// The paper's program on the soft cable: thresholds from the force it carries, release
// travels, confirmed contacts.
const Program& ElasticProgram() {
  static const Program p = Taught("paper-fig4-elastic");
  return p;
}

// One step of every skill the IR knows, each guarded but the transfers; LayDown turns.
Program EverySkill() {
  Program p = PaperProgram();
  const Step templ = p.steps[2];  // An EstablishContact of the paper program.
  p.steps.clear();
  for (const std::string& skill : KnownSkills()) {
    Step s = templ;
    s.skill = skill;
    s.index = static_cast<int>(p.steps.size());
    s.direction_W = Eigen::Vector3d(1, 2, -2).normalized();
    if (skill == "LayDown" || skill == "LiftUp") {
      s.has_rotation = true;
      s.rotation_axis_W = Eigen::Vector3d::UnitZ();
      s.rotation_angle = skill == "LayDown" ? 0.3 : -0.2;
    }
    s.speed = 0.01 + 0.001 * s.index;
    s.max_travel = 0.03 + 0.002 * s.index;
    s.timeout = 2 * s.max_travel / s.speed + 1;
    s.rotation_travel = s.has_rotation ? (skill == "LayDown" ? 0.5 * s.max_travel : 0.0) : 0.0;
    s.detect.rule = skill == "ReleaseContact" || skill == "PullOffEdge" ? "unload" : (s.has_rotation ? "turn" : "rise");
    s.rotation_pivot_T = s.has_rotation ? Eigen::Vector3d(-0.2, 0.001, 0) : Eigen::Vector3d::Zero();
    s.detect.threshold = 1.5;
    p.steps.push_back(s);
  }
  return p;
}

const ExportInfo kInfo{"17", 3, "demonstration 5", ""};

Artifact Make(const Program& p, Target t) {
  auto a = Emit(p, t, kInfo, io::ProgramToJson(p, 2));
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  return a.ok() ? *a : Artifact{};
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Golden files: VIREP_UPDATE_GOLDEN=1 rewrites them (review the diff before committing).
void ExpectGolden(const std::string& text, const std::string& name) {
  const std::string path = testing::SourcePath("tests/data/golden/" + name);
  if (std::getenv("VIREP_UPDATE_GOLDEN")) std::ofstream(path, std::ios::binary) << text;
  const auto want = io::ReadFile(path, 1 << 22);
  ASSERT_TRUE(want.ok()) << want.status().ToString() << " (VIREP_UPDATE_GOLDEN=1 creates it)";
  const std::vector<std::string> got_lines = Lines(text), want_lines = Lines(*want);
  for (size_t i = 0; i < std::max(got_lines.size(), want_lines.size()); ++i) {
    const std::string g = i < got_lines.size() ? got_lines[i] : "(end)", w = i < want_lines.size() ? want_lines[i] : "(end)";
    if (g == w) continue;
    ADD_FAILURE() << name << " changed at line " << i + 1 << ":\n  want: " << w << "\n  got:  " << g
                  << "\n(regenerate with VIREP_UPDATE_GOLDEN=1 and review the diff)";
    return;
  }
  EXPECT_EQ(text, *want) << name;
}

GTEST_TEST(EmitTest, GoldenFilesOfThePaperProgramAndOfEverySkill) {
  for (Target t : {Target::kUrscript, Target::kRapid, Target::kKrl, Target::kJson}) {
    ExpectGolden(Make(PaperProgram(), t).Joined(), std::string("paper.") + TargetName(t));
    ExpectGolden(Make(EverySkill(), t).Joined(), std::string("every-skill.") + TargetName(t));
  }
  Program no_turn = EverySkill();
  for (Step& s : no_turn.steps) {
    s.has_rotation = false;
    if (s.detect.rule == "turn") s.detect.rule = "rise";
  }
  ExpectGolden(Make(no_turn, Target::kRapidFc).Joined(), "every-skill-no-turn.rapid-fc");
  for (Target t : {Target::kUrscript, Target::kRapid, Target::kRapidFc, Target::kKrl}) {
    ExpectGolden(Make(ElasticProgram(), t).Joined(), std::string("paper-elastic.") + TargetName(t));
  }
}

GTEST_TEST(EmitTest, OutputIsDeterministic) {
  for (Target t : {Target::kUrscript, Target::kRapid, Target::kKrl}) {
    EXPECT_EQ(Make(PaperProgram(), t).Joined(), Make(PaperProgram(), t).Joined());
  }
}

// Every file opens with the header: program id and version, scene hash, demonstration,
// generator and library version, target controller.
GTEST_TEST(EmitTest, EveryFileCarriesTheHeader) {
  const Program& p = PaperProgram();
  for (Target t : {Target::kUrscript, Target::kRapid, Target::kKrl}) {
    const Artifact a = Make(p, t);
    ASSERT_FALSE(a.files.empty());
    for (const CodeFile& f : a.files) {
      const std::string head = f.text.substr(0, 1500);
      for (const std::string& want :
           {std::string("program: 17 version 3"), p.provenance.scene_sha256, p.provenance.demonstration_sha256,
            std::string("demonstration 5"), std::string("generator: virep ") + kGeneratorVersion,
            std::string("skill library ") + TargetName(t) + " " + kSkillLibraryVersion,
            std::string(DefaultControllerVersion(t))}) {
        EXPECT_NE(head.find(want), std::string::npos) << f.name << " lacks " << want;
      }
    }
  }
  auto custom = Emit(p, Target::kUrscript, {"17", 3, "", "PolyScope 3.15 (CB3)"});
  ASSERT_TRUE(custom.ok());
  EXPECT_NE(custom->files[0].text.find("for PolyScope 3.15 (CB3)"), std::string::npos);
}


std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(' ');
  return a == std::string::npos ? "" : s.substr(a);
}

// The numbers in the argument list of the first call of `fn` on `line` (nested brackets
// flattened), or empty.
std::vector<double> Numbers(const std::string& s) {
  std::vector<double> out;
  static const std::regex number(R"([-+]?[0-9]+\.?[0-9]*(?:[eE][-+]?[0-9]+)?)");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), number); it != std::sregex_iterator(); ++it) {
    out.push_back(std::stod(it->str()));
  }
  return out;
}

// URScript: def/thread/while/if close with end; one call per step; each guarded call's search
// pose is max_travel long along M (in the approach pose's tool frame) and carries the step's
// speed, timeout, alpha, threshold and retract distance.
void CheckUrscript(const Program& p, const std::string& text) {
  int depth = 0, calls = 0;
  size_t transfer_pose = 0;
  for (const std::string& raw : Lines(text)) {
    const std::string l = Trim(raw);
    if (l.empty() || l[0] == '#') continue;
    if (std::regex_search(l, std::regex(R"(^(def|thread|while|if)\b.*:$)"))) ++depth;
    if (l == "end") --depth;
    ASSERT_GE(depth, 0) << raw;
    EXPECT_EQ(l.find("nan"), std::string::npos) << raw;
    if (l.rfind("vr_turn(\"step ", 0) == 0) {  // name, pivot[3], end pose[6], n_W[3], margin, v, timeout, f_adapt, f_sup
      const std::vector<double> n = Numbers(l);
      ASSERT_EQ(n.size(), 1u + 3 + 6 + 3 + 5) << l;
      const Step& s = p.steps.at(static_cast<size_t>(n.at(0)));
      EXPECT_EQ(n[0], calls++) << l;
      EXPECT_EQ(s.detect.rule, "turn");
      EXPECT_NEAR((Eigen::Vector3d(n[1], n[2], n[3]) - s.rotation_pivot_T).norm(), 0, 2e-6) << l;
      EXPECT_NEAR(Eigen::Vector3d(n[10], n[11], n[12]).norm(), 1.0, 1e-5) << l;  // The face normal.
      EXPECT_NEAR(n[13], s.turn_margin, 1e-6);
      EXPECT_NEAR(n[14], s.speed, 1e-4);
      EXPECT_NEAR(n[15], s.timeout, 1e-3);
      EXPECT_NEAR(n[16], TurnAdaptForce(s.detect), 1e-3);
      EXPECT_NEAR(n[17], kSupervisionFactor * s.detect.threshold, 1e-3);  // Supervised.
      continue;
    }
    if (l.rfind("vr_transfer(\"step ", 0) == 0) {  // One per waypoint, then the goal.
      const std::vector<double> n = Numbers(l);
      const Step& s = p.steps.at(static_cast<size_t>(n.at(0)));
      ASSERT_FALSE(internal::Guarded(s)) << l;
      if (n[0] != calls - 1) {
        EXPECT_EQ(n[0], calls++) << l;
        transfer_pose = 0;
      }
      const std::vector<geometry::Pose> poses = internal::WithGoal(s);
      ASSERT_LT(transfer_pose, poses.size()) << l;
      EXPECT_NEAR((Eigen::Vector3d(n[1], n[2], n[3]) - poses[transfer_pose++].translation()).norm(), 0, 2e-6) << l;
      continue;
    }
    if (l.rfind("vr_guarded(\"step ", 0) == 0) {
      const std::vector<double> n = Numbers(l);
      const Step& s = p.steps.at(static_cast<size_t>(n.at(0)));
      EXPECT_EQ(n[0], calls) << l;
      EXPECT_NE(s.detect.rule, "turn") << l;
      ++calls;
      ASSERT_TRUE(internal::Guarded(s)) << l;
      ASSERT_EQ(n.size(), 1u + 6 + 1 + 1 + 1 + 3 + 1 + 6 + 1 + 1 + 1 + 1 + 1 + 6 + 1) << l;
      const Eigen::Vector3d rel(n[1], n[2], n[3]);
      EXPECT_NEAR(rel.norm(), s.max_travel, 2e-6) << l;
      EXPECT_NEAR(((s.approach.linear() * rel).normalized() - s.direction_W).norm(), 0, 1e-4) << l;
      EXPECT_NEAR(n[7], s.max_travel, 1e-6);
      EXPECT_NEAR(n[8], internal::TurnTravel(s), 1e-6);
      EXPECT_LE(n[8], n[7]);
      EXPECT_NEAR(n[9], s.speed, 1e-4);
      EXPECT_NEAR(n[13], s.timeout, 1e-3);
      EXPECT_GT(n[13], s.max_travel / s.speed);  // The timeout never cuts the travel short.
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(n[14 + i], s.detect.alpha[i], 1e-6);
      EXPECT_NEAR(n[20], s.detect.lever_length, 1e-4);
      EXPECT_NEAR(n[21], s.detect.threshold, 1e-3);
      EXPECT_GT(n[21], 0);
      EXPECT_NEAR(n[22], s.detect.release_travel, 1e-4);  // After an unload: on by this much.
      EXPECT_NEAR(n[23], std::max(s.detect.release_travel, s.on_fail.retract_distance), 1e-4);  // Unsensed.
      EXPECT_LE(n[23], s.max_travel + 1e-4);
      EXPECT_NEAR(n[24], s.detect.confirm_travel, 1e-4);
      EXPECT_NEAR(Eigen::Vector3d(n[25], n[26], n[27]).norm(), s.on_fail.retract_distance, 2e-6);
      EXPECT_LT(Eigen::Vector3d(n[25], n[26], n[27]).dot(rel), 0);  // Retract along -M.
      EXPECT_EQ(n[31], s.on_fail.retries);
      EXPECT_NE(l.find(s.detect.rule == "unload" ? ", True, " : ", False, "), std::string::npos) << l;
      // The whole turn, made at omega over the turn travel.
      const double turn = Eigen::Vector3d(n[4], n[5], n[6]).norm();
      EXPECT_NEAR(turn, s.has_rotation ? std::abs(s.rotation_angle) : 0.0, 2e-6) << l;
      EXPECT_NEAR(Eigen::Vector3d(n[10], n[11], n[12]).norm() * n[8] / n[9], turn, 1e-5) << l;
    }
  }
  EXPECT_EQ(depth, 0);
  EXPECT_EQ(calls, static_cast<int>(p.steps.size()));
}

GTEST_TEST(EmitTest, UrscriptIsBalancedAndEveryGuardedMoveIsBounded) {
  for (const Program& p : {PaperProgram(), EverySkill()}) CheckUrscript(p, Make(p, Target::kUrscript).files.at(0).text);
}

// RAPID: blocks balanced; every VAR/PERS assigned is declared; one call per step, each guarded
// call's search (mm) is 1000 max_travel long.
// The numbers of a vrGuarded (step, rel[7], speeddata[4], alpha[6], ...) or vrGuardedFC (step,
// rel[7], dist mm, vmax mm/s, timeout, alpha[6], ...) call: the rule's parameters in the units
// the library reads (FC: mm of travel; the sensor box: s), the moves after it in mm.
void CheckRapidRule(const Step& s, const std::vector<double>& n, bool fc, const std::string& l) {
  const size_t k = fc ? 11 : 12;  // alpha
  ASSERT_EQ(n.size(), k + 32) << l;
  if (fc) {
    EXPECT_NEAR(n[8], 1000 * s.max_travel, 0.01) << l;  // mm, as Distance(CPos, ...) reads
    EXPECT_NEAR(n[9], 1000 * s.speed, 0.05) << l;        // mm/s, as FCSupvTCPSpeed and speeddata read
    EXPECT_NEAR(n[10], s.timeout, 1e-3) << l;
  } else {
    EXPECT_NEAR(n[8], 1000 * s.speed, 0.05) << l;
  }
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(n[k + i], s.detect.alpha[i], 1e-6) << l;
  EXPECT_NEAR(n[k + 6], s.detect.lever_length, 1e-4) << l;
  EXPECT_NEAR(n[k + 7], s.detect.threshold, 1e-3) << l;
  EXPECT_NEAR(n[k + 8], fc ? 1000 * internal::RampTravel(s) : internal::RampTime(s), 0.01) << l;
  EXPECT_NEAR(n[k + 9], fc ? 1000 * s.detect.confirm_travel : s.detect.confirm_travel / s.speed, 0.01) << l;
  const bool unload = s.detect.rule == "unload";
  const auto mm = [&](size_t at) { return Eigen::Vector3d(n[at], n[at + 1], n[at + 2]).norm(); };
  EXPECT_NEAR(mm(k + 10), unload ? 1000 * s.detect.release_travel : 0.0, 0.02) << l;   // clear
  EXPECT_NEAR(mm(k + 17), unload ? 1000 * UnsensedReleaseTravel(s) : 0.0, 0.02) << l;  // unsensed
  EXPECT_NEAR(mm(k + 24), 1000 * s.on_fail.retract_distance, 0.02) << l;                // back
  EXPECT_EQ(n[k + 31], s.on_fail.retries) << l;
}

void CheckRapid(const Program& p, const Artifact& a, bool fc) {
  ASSERT_EQ(a.files.size(), 2u);
  int calls = 0;
  std::set<std::string> declared, all_used;  // Module-wide: the library serves the main module.
  for (const CodeFile& f : a.files) {
    std::map<std::string, int> open;
    std::set<std::string> used;
    for (const std::string& raw : Lines(f.text)) {
      const std::string l = Trim(raw);
      if (l.empty() || l[0] == '!') continue;
      for (const char* kw : {"MODULE", "PROC", "FUNC", "WHILE", "IF"}) {
        const std::string k = kw;
        const bool opens = l.rfind(k + " ", 0) == 0 && (k != "IF" || l.find(" THEN") != std::string::npos);
        if (opens) ++open[k];
        if (l.rfind("END" + k, 0) == 0) --open[k];
        EXPECT_GE(open[k], 0) << f.name << ": " << raw;
      }
      std::smatch m;
      if (std::regex_search(l, m, std::regex(R"(^(?:VAR|PERS) \w+ (\w+))"))) declared.insert(m[1]);
      if (std::regex_search(l, m, std::regex(R"(^(?:PROC|FUNC \w+) (\w+)\()"))) declared.insert(m[1]);
      // Our names are camelCase (pStart, tVrGripper, vrSearchFC); every one used is declared
      // (digital inputs, di..., live in the I/O configuration).
      const std::string code = l.substr(0, l.find('"'));
      static const std::regex camel(R"(\b([a-z]+[A-Z]\w*))");
      for (auto it = std::sregex_iterator(code.begin(), code.end(), camel); it != std::sregex_iterator(); ++it) {
        const std::string n = (*it)[1];
        if (n.rfind("di", 0) != 0 && n.rfind("do", 0) != 0) used.insert(n);
      }
      if (std::regex_search(l, m, std::regex(R"(^(?:PROC|FUNC \w+) \w+\((.*)\))"))) {
        const std::string params = m[1];
        static const std::regex param(R"((?:num|bool|string|pose|robtarget|speeddata|fcforcevector) (\w+))");
        for (auto it = std::sregex_iterator(params.begin(), params.end(), param); it != std::sregex_iterator(); ++it) {
          declared.insert((*it)[1]);
        }
      }
      if (std::regex_search(l, m, std::regex(R"(^(\w+)(?:\.\w+)? :=)"))) {
        EXPECT_TRUE(declared.count(m[1])) << f.name << ": " << m[1] << " assigned, never declared";
      }
      if (l.rfind("vrTurn ", 0) == 0) {  // step, mid pose, end pose, speed: the end is the whole turn
        const std::vector<double> n = Numbers(l);
        const Step& s = p.steps.at(static_cast<size_t>(n.at(0)));
        EXPECT_EQ(n[0], calls++) << l;
        const geometry::Pose end = internal::TurnRelative(s, 1.0);
        EXPECT_NEAR(Eigen::Vector3d(n[8], n[9], n[10]).norm(), 1000 * end.translation().norm(), 0.02) << l;
      }
      if (l.rfind(fc ? "vrGuardedFC " : "vrGuarded ", 0) == 0 || l.rfind("vrTransfer ", 0) == 0) {
        const std::vector<double> n = Numbers(l);
        const Step& s = p.steps.at(static_cast<size_t>(n.at(0)));
        if (internal::Guarded(s) || n[0] != calls - 1) {  // A transfer: a line per pose.
          EXPECT_EQ(n[0], calls++) << l;
        }
        if (internal::Guarded(s)) {  // vrGuarded(FC) step, rel, ...
          EXPECT_NE(s.detect.rule, "turn") << l;
          EXPECT_NEAR(Eigen::Vector3d(n[1], n[2], n[3]).norm(), 1000 * s.max_travel, 0.02) << l;
          CheckRapidRule(s, n, fc, l);
        }
      }
    }
    for (const auto& [k, depth] : open) EXPECT_EQ(depth, 0) << f.name << ": " << k;
    all_used.insert(used.begin(), used.end());
  }
  for (const std::string& n : all_used) EXPECT_TRUE(declared.count(n)) << n << " used, never declared";
  EXPECT_EQ(calls, static_cast<int>(p.steps.size()));
}

GTEST_TEST(EmitTest, RapidIsBalancedDeclaredAndBounded) {
  for (const Program& p : {PaperProgram(), EverySkill(), ElasticProgram()}) CheckRapid(p, Make(p, Target::kRapid), false);
  CheckRapid(ElasticProgram(), Make(ElasticProgram(), Target::kRapidFc), true);
  Program no_turn = EverySkill();
  for (Step& s : no_turn.steps) {
    s.has_rotation = false;
    if (s.detect.rule == "turn") s.detect.rule = "rise";
  }
  const Artifact fc = Make(no_turn, Target::kRapidFc);
  CheckRapid(no_turn, fc, true);
  // Force control only with its supervision.
  const std::string& lib = fc.files.at(1).text;
  for (const char* want : {"FCAct", "FCDeact", "FCSupvForce", "FCSupvTCPSpeed", "FCCalib", "ClkRead(c) < timeout"}) {
    EXPECT_NE(lib.find(want), std::string::npos) << want;
  }
}

// KRL: DEF/END, DEFDAT/ENDDAT, WHILE, IF balanced; names at most 24 characters; variables
// assigned are declared (DECL, parameters, the library's .dat) or system variables; the
// interrupts of a search are declared where $ADVANCE = 0 is set, one level above the LIN that
// RESUME abandons; every guarded call's frame is 1000 max_travel long.
void CheckKrl(const Program& p, const Artifact& a) {
  ASSERT_EQ(a.files.size(), 4u);
  std::set<std::string> globals;
  for (const CodeFile& f : a.files) {
    std::smatch m;
    for (const std::string& raw : Lines(f.text)) {
      const std::string l = Trim(raw);
      if (std::regex_search(l, m, std::regex(R"(^(?:DECL GLOBAL \w+|SIGNAL) (\w+))"))) globals.insert(m[1]);
    }
  }
  int calls = 0;
  std::vector<double> arm;
  for (const CodeFile& f : a.files) {
    std::map<std::string, int> open;
    std::set<std::string> local;
    bool advance_zero = false;
    for (const std::string& raw : Lines(f.text)) {
      const std::string l = Trim(raw);
      if (l.empty() || l[0] == ';' || l[0] == '&') continue;
      std::smatch m;
      if (std::regex_search(l, m, std::regex(R"(^(?:GLOBAL )?DEF (\w+)\((.*)\))"))) {
        ++open["DEF"];
        EXPECT_LE(m[1].length(), 24) << l;
        local.clear();
        advance_zero = false;
      }
      if (l == "END") --open["DEF"];
      if (l.rfind("DEFDAT", 0) == 0) ++open["DEFDAT"];
      if (l == "ENDDAT") --open["DEFDAT"];
      if (l.rfind("WHILE ", 0) == 0) ++open["WHILE"];
      if (l == "ENDWHILE") --open["WHILE"];
      if (l.rfind("IF ", 0) == 0) ++open["IF"];
      if (l == "ENDIF") --open["IF"];
      for (const auto& [k, d] : open) EXPECT_GE(d, 0) << f.name << ": " << raw;
      if (std::regex_search(l, m, std::regex(R"(^DECL (?:\w+) (.*))"))) {
        std::string names = m[1];
        static const std::regex name(R"((\w+))");
        for (auto it = std::sregex_iterator(names.begin(), names.end(), name); it != std::sregex_iterator(); ++it) {
          local.insert((*it)[1]);
        }
      }
      if (l == "$ADVANCE = 0") advance_zero = true;
      if (l.rfind("INTERRUPT ON", 0) == 0) {
        EXPECT_TRUE(advance_zero) << f.name << ": INTERRUPT ON before $ADVANCE = 0";
      }
      if (l.rfind("INTERRUPT DECL", 0) == 0) {
        EXPECT_TRUE(std::regex_search(f.text, std::regex("DEF vr_search\\(")));
      }
      if (std::regex_search(l, m, std::regex(R"(^(\w+) = )"))) {
        EXPECT_TRUE(local.count(m[1]) || globals.count(m[1])) << f.name << ": " << m[1] << " assigned, never declared";
      }
      if (l.rfind("vr_arm(", 0) == 0) arm = Numbers(l);
      if (l.rfind("vr_turn(", 0) == 0) {  // step, mid frame, end frame, speed
        const std::vector<double> n = Numbers(l);
        const Step& s = p.steps.at(static_cast<size_t>(n.at(0)));
        EXPECT_EQ(n[0], calls++) << l;
        const geometry::Pose end = internal::TurnRelative(s, 1.0);
        EXPECT_NEAR(Eigen::Vector3d(n[7], n[8], n[9]).norm(), 1000 * end.translation().norm(), 0.02) << l;
        EXPECT_NEAR(n[13], s.speed, 1e-4) << l;
      }
      if (l.rfind("vr_guarded(", 0) == 0 || l.rfind("vr_transfer(", 0) == 0) {
        const std::vector<double> n = Numbers(l);
        const Step& s = p.steps.at(static_cast<size_t>(n.at(0)));
        if (internal::Guarded(s) || n[0] != calls - 1) {  // A transfer: a line per pose.
          EXPECT_EQ(n[0], calls++) << l;
        }
        if (internal::Guarded(s)) {  // vr_guarded(step, rel, v, timeout, unload, clear, unsensed, back, retries)
          EXPECT_NE(s.detect.rule, "turn") << l;
          ASSERT_EQ(n.size(), 28u) << l;
          EXPECT_NEAR(Eigen::Vector3d(n[1], n[2], n[3]).norm(), 1000 * s.max_travel, 0.02) << l;
          EXPECT_NEAR(n[7], s.speed, 1e-4) << l;
          EXPECT_NEAR(n[8], s.timeout, 1e-3) << l;
          const bool unload = s.detect.rule == "unload";
          EXPECT_NE(l.find(unload ? ", TRUE, " : ", FALSE, "), std::string::npos) << l;
          EXPECT_NEAR(Eigen::Vector3d(n[9], n[10], n[11]).norm(), unload ? 1000 * s.detect.release_travel : 0.0, 0.02) << l;
          EXPECT_NEAR(Eigen::Vector3d(n[15], n[16], n[17]).norm(), unload ? 1000 * UnsensedReleaseTravel(s) : 0.0, 0.02) << l;
          EXPECT_NEAR(Eigen::Vector3d(n[21], n[22], n[23]).norm(), 1000 * s.on_fail.retract_distance, 0.02) << l;
          // The contact logic armed just before: alpha, lever, threshold, rule, ramp s, confirm s.
          ASSERT_EQ(arm.size(), 11u) << l;
          for (int i = 0; i < 6; ++i) EXPECT_NEAR(arm[static_cast<size_t>(i)], s.detect.alpha[static_cast<size_t>(i)], 1e-6) << l;
          EXPECT_NEAR(arm[7], s.detect.threshold, 1e-3) << l;
          EXPECT_EQ(arm[8], unload ? 2 : 1) << l;
          EXPECT_NEAR(arm[9], internal::RampTime(s), 1e-3) << l;
          EXPECT_NEAR(arm[10], s.detect.confirm_travel / s.speed, 1e-3) << l;
          arm.clear();
        }
      }
    }
    for (const auto& [k, depth] : open) EXPECT_EQ(depth, 0) << f.name << ": " << k;
  }
  EXPECT_EQ(calls, static_cast<int>(p.steps.size()));
  // RESUME only in the interrupt routines, which are called from the level that declared them.
  std::string routine;
  int resumes = 0;
  for (const std::string& raw : Lines(a.files.at(2).text)) {
    std::smatch m;
    if (std::regex_search(raw, m, std::regex(R"(^(?:GLOBAL )?DEF (\w+)\()"))) routine = m[1];
    if (Trim(raw) != "RESUME") continue;
    ++resumes;
    EXPECT_TRUE(routine == "vr_on_contact" || routine == "vr_on_timeout") << "RESUME in " << routine;
  }
  EXPECT_EQ(resumes, 2);
}

GTEST_TEST(EmitTest, KrlIsBalancedDeclaredAndBounded) {
  for (const Program& p : {PaperProgram(), EverySkill(), ElasticProgram()}) CheckKrl(p, Make(p, Target::kKrl));
}

GTEST_TEST(EmitTest, NoForceCodeWithoutSupervisionOrFromAnInvalidStep) {
  const auto refused = [](Program p, const std::string& want, Target t = Target::kUrscript) {
    auto a = Emit(p, t, kInfo);
    ASSERT_FALSE(a.ok()) << want;
    EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(a.status().message().find(want), std::string::npos) << a.status().message();
  };
  Program p = PaperProgram();
  p.steps[2].timeout = 0;
  refused(p, "steps[2] (EstablishContact) has no timeout");
  p = PaperProgram();
  p.steps[3].detect.threshold = 0;
  refused(p, "steps[3] (LayDown) has no force threshold");
  p = PaperProgram();
  p.steps[4].valid = false;
  refused(p, "steps[4] (ReleaseContact) is marked invalid");
  p = PaperProgram();
  p.steps[2].has_direction = false;
  refused(p, "steps[2] (EstablishContact) has no motion direction");
  p = PaperProgram();
  p.steps[2].speed = -1;
  refused(p, "speed and max_travel must be > 0");
  p.steps.clear();
  refused(p, "no steps");
  // A turn runs position-controlled (vrTurn) in both RAPID libraries.
  const Artifact fc = Make(PaperProgram(), Target::kRapidFc);
  EXPECT_NE(fc.files.at(0).text.find("    vrTurn 3, "), std::string::npos);
  EXPECT_FALSE(Emit(PaperProgram(), Target::kJson, kInfo, "").ok());  // JSON needs the IR text.
}

GTEST_TEST(EmitTest, TargetsParseAndNumbersPrintFixed) {
  for (const char* name : {"urscript", "rapid", "rapid-fc", "krl", "json"}) {
    auto t = ParseTarget(name);
    ASSERT_TRUE(t.ok()) << name;
    EXPECT_STREQ(TargetName(*t), name);
  }
  EXPECT_NE(ParseTarget("fanuc").status().message().find("expected urscript, rapid, rapid-fc, krl or json"),
            std::string::npos);
  EXPECT_EQ(internal::Fixed(-0.0000001, 4), "0.0000");
  EXPECT_EQ(internal::Fixed(-1.5, 2), "-1.50");
  EXPECT_EQ(internal::Fixed(1e30, 1).size(), 33u);  // Never cut.
  EXPECT_EQ(internal::Identifier({"../a b", 2, "", ""}), "virep____a_b_v2");
  EXPECT_LE(internal::Identifier({std::string(100, '9'), 123456, "", ""}).size(), 24u);
}

}  // namespace
}  // namespace virep::program
