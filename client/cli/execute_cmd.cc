#include "client/cli/execute_cmd.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "client/cli/cli_common.h"
#include "common/exec/executor.h"
#include "common/io/demo_csv.h"
#include "common/io/file.h"
#include "common/io/program_json.h"
#include "common/io/scene_io.h"

namespace virep::cli {

namespace {

using Json = nlohmann::json;

int Fail(const Status& s) {
  std::fprintf(stderr, "virep: %s\n", Printable(s.message(), 2000).c_str());
  return ExitCode(s);
}

// SEED,MM,DEG: shift up to MM millimetres and turn up to DEG degrees per composed object.
Result<exec::Perturbation> ParsePerturb(const std::string& text, std::uint64_t default_seed) {
  exec::Perturbation p;
  p.seed = default_seed;
  if (text.empty()) return p;
  std::istringstream in(text);
  unsigned long long seed = 0;
  double mm = 0, deg = 0;
  char c1 = 0, c2 = 0;
  if (!(in >> seed >> c1 >> mm >> c2 >> deg) || c1 != ',' || c2 != ',' || !in.eof() || !std::isfinite(mm) ||
      !std::isfinite(deg) || mm < 0 || mm > 100 || deg < 0 || deg > 90) {
    return Status::InvalidArgument("--perturb takes SEED,MM,DEG (MM in [0, 100], DEG in [0, 90]), got \"" +
                                   Printable(text, 40) + "\"");
  }
  p.seed = seed;
  p.shift = mm * 1e-3;
  p.turn = deg * M_PI / 180.0;
  return p;
}

// L(a,b,c,d) of a detection (null when none was fitted: transfers, turns, unsensed releases).
Json FeatureJson(const exec::SkillReport& s) {
  if (!s.feature.ok) return nullptr;
  const exec::FeatureFit& f = s.feature;
  return {{"lambda0", f.lambda0}, {"a", f.a}, {"b", f.b}, {"c", f.c}, {"d", f.d}, {"shape", f.shape},
          {"rss_line", f.rss_line}, {"rss", f.rss}, {"expected_signs", s.feature_signs}};
}

Json SkillJson(const exec::SkillReport& s) {
  Json j = {{"step", s.step},          {"skill", s.skill},       {"expected", s.expected},
          {"reached", s.reached},    {"detected", s.detected}, {"attempts", s.attempts},
          {"travel", s.travel},      {"time", s.time},         {"signal", std::isfinite(s.signal) ? s.signal : 0.0},
          {"needed", s.needed},      {"peak_force", s.peak_force}, {"outcome", exec::ToString(s.outcome)},
          {"sensed", s.sensed}};
  j["feature"] = FeatureJson(s);
  return j;
}

Json ResultJson(const exec::ExecResult& r) {
  Json skills = Json::array();
  for (const auto& s : r.skills) skills.push_back(SkillJson(s));
  return {{"success", r.success}, {"final_state", r.final_state}, {"expected_final", r.expected_final},
          {"failure", r.failure}, {"time", r.time},               {"undone_frames", r.undone},
          {"skills", skills}};
}

}  // namespace

void PrintExecutionTable(const exec::ExecResult& r) {
  std::printf("%4s  %-17s %-8s %-8s %5s %9s %7s  %s\n", "step", "skill", "detected", "outcome", "tries", "travel/mm",
              "time/s", "expected -> reached");
  for (const auto& s : r.skills) {
    std::printf("%4d  %-17s %-8s %-8s %5d %9.1f %7.2f  %s -> %s\n", s.step, s.skill.c_str(),
                !s.sensed ? "unsensed" : (s.detected ? "yes" : "no"),
                exec::ToString(s.outcome), s.attempts, 1000 * s.travel, s.time, s.expected.c_str(),
                s.outcome == exec::Outcome::kSkipped ? "-" : s.reached.c_str());
  }
  std::printf("%s: final state %s (expected %s) after %.2f s simulated%s\n", r.success ? "SUCCESS" : "FAILED",
              r.final_state.c_str(), r.expected_final.c_str(), r.time, r.failure.empty() ? "" : (" - " + r.failure).c_str());
  if (r.undone > 0) std::printf("warning: the DLO solver undid %ld frames; the result is built on them\n", r.undone);
}

Result<std::optional<exec::Perturbation>> ParsePerturbation(const std::string& text) {
  if (text.empty()) return std::optional<exec::Perturbation>();
  auto p = ParsePerturb(text, 0);
  if (!p.ok()) return p.status();
  return std::optional<exec::Perturbation>(*p);
}

std::string ExecutionReportJson(const exec::ExecResult& r, const std::optional<exec::Perturbation>& p,
                                const std::vector<std::string>& warnings) {
  Json j = ResultJson(r);
  j["format"] = "virep-execution/1";
  j["perturbation"] = p ? Json{{"seed", p->seed}, {"shift", p->shift}, {"turn", p->turn}} : Json(nullptr);
  j["warnings"] = warnings;
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

namespace {

struct Loaded {
  io::LoadedScene scene;
  program::Program program;
  std::vector<std::string> warnings;
};

Result<Loaded> Load(const ExecuteArgs& a) {
  auto scene = io::ReadSceneFile(a.scene);
  if (!scene.ok()) return scene.status();
  auto text = io::ReadFile(a.program, 64 << 20);
  if (!text.ok()) return text.status();
  auto prog = io::ProgramFromJson(*text, a.program);
  if (!prog.ok()) return prog.status();
  Loaded l{*std::move(scene), *std::move(prog), {}};
  if (l.program.provenance.scene_sha256 != l.scene.sha256) {
    const std::string what = "the program was generated on scene \"" + Printable(l.program.provenance.scene_name, 60) +
                             "\" (sha256 " + Printable(l.program.provenance.scene_sha256, 64) + "), not on " +
                             a.scene + " (sha256 " + l.scene.sha256 + ")";
    if (!a.allow_scene_mismatch) return Status::InvalidArgument(what + "; --allow-scene-mismatch runs it anyway");
    l.warnings.push_back(what);
  }
  return l;
}

double Ms(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

int RunOnce(const ExecuteArgs& a, const Loaded& l) {
  auto p = ParsePerturb(a.perturb, a.seed);
  if (!p.ok()) return Fail(p.status());
  std::optional<world::Scene> perturbed;
  if (!a.perturb.empty()) {
    auto s = exec::Perturb(l.scene.scene, *p);
    if (!s.ok()) return Fail(s.status());
    perturbed = *std::move(s);
  }
  exec::ExecOptions options;
  options.seed = a.seed;
  auto r = exec::Execute(perturbed ? *perturbed : l.scene.scene, l.program, options);
  if (!r.ok()) return Fail(r.status());
  if (a.json) {
    std::fputs(ExecutionReportJson(*r, a.perturb.empty() ? std::nullopt : std::optional<exec::Perturbation>(*p), l.warnings)
                   .c_str(),
               stdout);
  } else {
    PrintExecutionTable(*r);
  }
  for (const auto& w : l.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return r->success ? kOk : kRuntime;
}

// N perturbed copies of the scene (seeds seed .. seed + N - 1): the skill program against a
// replay of the demonstration's device poses, both judged by the demonstrated final state.
int RunStudy(const ExecuteArgs& a, const Loaded& l) {
  if (a.demo.empty()) return Fail(Status::InvalidArgument("--study needs --demo (the replay baseline replays it)"));
  auto demo = io::ReadDemoFile(a.demo);
  if (!demo.ok()) return Fail(demo.status());
  auto base = ParsePerturb(a.perturb.empty() ? std::to_string(a.seed) + ",5,3" : a.perturb, a.seed);
  if (!base.ok()) return Fail(base.status());
  const std::string expected = l.program.steps.back().to_state;
  int program_ok = 0, replay_ok = 0;
  double program_ms = 0, replay_ms = 0;
  Json trials = Json::array();
  for (int i = 0; i < a.study; ++i) {
    exec::Perturbation p = *base;
    p.seed = base->seed + static_cast<std::uint64_t>(i);
    auto scene = exec::Perturb(l.scene.scene, p);
    if (!scene.ok()) return Fail(scene.status());
    exec::ExecOptions options;
    options.seed = p.seed;
    const auto t0 = std::chrono::steady_clock::now();
    auto run = exec::Execute(*scene, l.program, options);
    const auto t1 = std::chrono::steady_clock::now();
    auto replay = exec::ReplayPoses(*scene, *demo, expected, options);
    const auto t2 = std::chrono::steady_clock::now();
    if (!run.ok()) return Fail(run.status());
    if (!replay.ok()) return Fail(replay.status());
    program_ms += Ms(t1 - t0);
    replay_ms += Ms(t2 - t1);
    program_ok += run->success;
    replay_ok += replay->success;
    trials.push_back({{"seed", p.seed},
                      {"program", {{"success", run->success}, {"final_state", run->final_state}, {"failure", run->failure}}},
                      {"replay", {{"success", replay->success}, {"final_state", replay->final_state}}}});
    if (!a.json) {
      std::printf("trial %3d seed %llu: program %-7s replay %-7s %s\n", i + 1, static_cast<unsigned long long>(p.seed),
                  run->success ? "ok" : "FAILED", replay->success ? "ok" : "FAILED", run->failure.c_str());
    }
  }
  const double n = a.study;
  if (a.json) {
    Json j = {{"format", "virep-study/1"},
              {"trials", a.study},
              {"perturbation", {{"first_seed", base->seed}, {"shift", base->shift}, {"turn", base->turn}}},
              {"expected_final", expected},
              {"program", {{"successes", program_ok}, {"rate", program_ok / n}, {"ms_per_trial", program_ms / n}}},
              {"replay", {{"successes", replay_ok}, {"rate", replay_ok / n}, {"ms_per_trial", replay_ms / n}}},
              {"per_trial", trials},
              {"warnings", l.warnings}};
    std::fputs((j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n").c_str(), stdout);
  } else {
    std::printf("\n%d perturbed scenes (objects shifted up to %.1f mm, turned up to %.1f degrees; seeds %llu-%llu)\n",
                a.study, 1000 * base->shift, base->turn * 180 / M_PI, static_cast<unsigned long long>(base->seed),
                static_cast<unsigned long long>(base->seed + a.study - 1));
    std::printf("  skill program:  %3d of %d reached %s (%.0f %%), %.0f ms per trial\n", program_ok, a.study,
                expected.c_str(), 100 * program_ok / n, program_ms / n);
    std::printf("  pose replay:    %3d of %d reached %s (%.0f %%), %.0f ms per trial\n", replay_ok, a.study,
                expected.c_str(), 100 * replay_ok / n, replay_ms / n);
  }
  for (const auto& w : l.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return kOk;
}

}  // namespace

CLI::App* AddExecuteCommand(CLI::App* app, ExecuteArgs* a) {
  CLI::App* e = app->add_subcommand(
      "execute", "run a skill program in simulation (robot, DLO, wrist F/T sensor); --study N: robustness study");
  e->add_option("--scene", a->scene, "scene file")->required();
  e->add_option("--program", a->program, "program IR (virep-program/1)")->required();
  e->add_option("--perturb", a->perturb, "SEED,MM,DEG: move objects up to MM mm and DEG degrees (study: first seed)");
  e->add_option("--study", a->study, "N perturbed scenes: the program's success rate beside a pose replay's")
      ->check(CLI::Range(1, 10000));
  e->add_option("--demo", a->demo, "the demonstration CSV (the replay baseline of --study)");
  e->add_option("--seed", a->seed, "sensor noise seed (default 1)");
  e->add_flag("--allow-scene-mismatch", a->allow_scene_mismatch, "run a program generated on another scene");
  e->add_flag("--json", a->json, "one JSON object (virep-execution/1, virep-study/1)");
  return e;
}

int Execute(const ExecuteArgs& a) {
  auto loaded = Load(a);
  if (!loaded.ok()) return Fail(loaded.status());
  return a.study > 0 ? RunStudy(a, *loaded) : RunOnce(a, *loaded);
}

}  // namespace virep::cli
