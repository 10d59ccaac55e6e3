// `virep`: the off-line and admin command line (`architecture.md` §1, §4).
//
// Exit codes (§4.5): 0 success; 1 runtime failure; 2 bad usage or bad input.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "client/cli/archive_cmd.h"
#include "common/io/analysis_json.h"
#include "common/io/analysis_text.h"
#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "common/teach/tremor.h"

namespace {

using virep::Status;
using virep::StatusCode;

constexpr int kOk = 0, kRuntime = 1, kUsage = 2;

const char* kMainHelp = R"(virep - virtual robot programming for deformable linear objects

Usage: virep <command> [options]

Commands:
  analyze          run the off-line pipeline on a scene and a demonstration
  simulate         run only the DLO simulation on a scene and a demonstration
  scene validate   check a scene file
  demo tremor      add synthetic hand tremor and sensor noise to a demonstration
  archive          the demonstration and program archive (list, show, export, import,
                   reanalyze, delete, program ...); see virep archive --help
  program          program versions: list, show, status (= virep archive program)
  help             show this help (also: virep <command> --help)
  version          print the version

Exit codes: 0 success, 1 runtime failure, 2 bad usage or bad input.
)";

const char* kAnalyzeHelp = R"(Usage: virep analyze --scene SCENE.json --demo DEMO.csv [--json] [--per-sample]

Runs the whole off-line pipeline: DLO shape per sample, contact detection and
classification, contact-state selection, runs of states (as in the paper's Table 1),
validated transitions and the generated skill program.

  --scene FILE     scene file (virep-scene/1)
  --demo FILE      demonstration CSV (t,x,y,z,qw,qx,qy,qz[,grip])
  --json           print one JSON object (virep-analysis/1) instead of tables
  --per-sample     with --json: add the selected state of every sample
  --program FILE   also write the program IR (virep-program/1) to FILE
)";

const char* kSimulateHelp = R"(Usage: virep simulate --scene SCENE.json --demo DEMO.csv --json [--every N]

Runs only the DLO simulation (rigid RLO or elastic rod, with contacts, gripper coupling and
the wrench the DLO exerts on the gripper) through the demonstration and prints one JSON object
(virep-simulation/1) with the last frame, or every N-th frame and the last.
)";

const char* kSceneHelp = R"(Usage: virep scene validate FILE [--json]

Parses and checks a scene file: JSON syntax, known keys, types, convex and
non-degenerate objects, unique ids, DLO parameters. Prints a summary, or the error
with the file and JSON path, and exits 2 on a bad scene.
)";

const char* kTremorHelp = R"(Usage: virep demo tremor --in DEMO.csv --out OUT.csv [--seed N]
                          [--amplitude-mm LO:HI] [--frequency-hz LO:HI] [--noise-mm SIGMA]

Adds physiological tremor (default 8-12 Hz, 0.1-0.5 mm per axis) and white position
noise (default 0.02 mm) to every device pose, deterministically for a seed.
)";

int Fail(const Status& s) {
  std::cerr << "virep: " << s.message() << "\n";
  return s.code() == StatusCode::kInvalidArgument || s.code() == StatusCode::kNotFound ||
                 s.code() == StatusCode::kIoError
             ? kUsage
             : kRuntime;
}

int Usage(const std::string& msg, const char* help) {
  std::cerr << "virep: " << msg << "\n\n" << help;
  return kUsage;
}

bool HasHelp(const std::vector<std::string>& args) {
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") return true;
  }
  return false;
}

// Reads "--key value" options; flags listed in `flags` take no value.
bool ParseOptions(const std::vector<std::string>& args, const std::vector<std::string>& with_value,
                  const std::vector<std::string>& flags, std::vector<std::pair<std::string, std::string>>* out,
                  std::string* error) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    bool known = false;
    for (const auto& f : flags) {
      if (a == f) {
        out->push_back({a, ""});
        known = true;
      }
    }
    for (const auto& k : with_value) {
      if (a == k) {
        if (i + 1 >= args.size()) {
          *error = a + " needs a value";
          return false;
        }
        out->push_back({a, args[++i]});
        known = true;
      }
    }
    if (!known) {
      *error = "unknown argument \"" + a + "\"";
      return false;
    }
  }
  return true;
}

std::string Get(const std::vector<std::pair<std::string, std::string>>& opts, const std::string& key) {
  for (const auto& [k, v] : opts) {
    if (k == key) return v;
  }
  return "";
}
bool Has(const std::vector<std::pair<std::string, std::string>>& opts, const std::string& key) {
  for (const auto& [k, v] : opts) {
    if (k == key) return true;
  }
  return false;
}

std::string Vec(const Eigen::Vector3d& v, int precision = 4) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "[%.*f, %.*f, %.*f]", precision, v.x(), precision, v.y(),
                precision, v.z());
  return buf;
}

void PrintHuman(const virep::teach::AnalysisResult& r) { std::fputs(virep::io::AnalysisToText(r).c_str(), stdout); }

int Analyze(const std::vector<std::string>& args) {
  if (HasHelp(args)) {
    std::cout << kAnalyzeHelp;
    return kOk;
  }
  std::vector<std::pair<std::string, std::string>> opts;
  std::string error;
  if (!ParseOptions(args, {"--scene", "--demo", "--program"}, {"--json", "--per-sample"}, &opts,
                    &error)) {
    return Usage(error, kAnalyzeHelp);
  }
  if (!Has(opts, "--scene") || !Has(opts, "--demo")) {
    return Usage("--scene and --demo are required", kAnalyzeHelp);
  }
  auto scene = virep::io::ReadSceneFile(Get(opts, "--scene"));
  if (!scene.ok()) return Fail(scene.status());
  auto demo = virep::io::ReadDemoFile(Get(opts, "--demo"));
  if (!demo.ok()) return Fail(demo.status());
  auto result = virep::teach::Analyze(scene->scene, scene->sha256, *demo, {});
  if (!result.ok()) return Fail(result.status());
  if (Has(opts, "--program")) {
    std::ofstream out(Get(opts, "--program"));
    out << virep::io::ProgramToJson(result->program, 2) << "\n";
    if (!out) return Fail(Status::Internal("cannot write " + Get(opts, "--program")));
  }
  if (Has(opts, "--json")) {
    std::cout << virep::io::AnalysisToJson(*result, Has(opts, "--per-sample")) << "\n";
  } else {
    PrintHuman(*result);
  }
  return kOk;
}

int Simulate(const std::vector<std::string>& args) {
  if (HasHelp(args)) {
    std::cout << kSimulateHelp;
    return kOk;
  }
  std::vector<std::pair<std::string, std::string>> opts;
  std::string error;
  if (!ParseOptions(args, {"--scene", "--demo", "--every"}, {"--json"}, &opts, &error)) {
    return Usage(error, kSimulateHelp);
  }
  if (!Has(opts, "--scene") || !Has(opts, "--demo")) {
    return Usage("--scene and --demo are required", kSimulateHelp);
  }
  long every = 0;
  if (Has(opts, "--every")) {
    const std::string v = Get(opts, "--every");
    char* end = nullptr;
    every = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || every < 1) return Usage("--every takes a positive integer", kSimulateHelp);
  }
  auto scene = virep::io::ReadSceneFile(Get(opts, "--scene"));
  if (!scene.ok()) return Fail(scene.status());
  auto demo = virep::io::ReadDemoFile(Get(opts, "--demo"));
  if (!demo.ok()) return Fail(demo.status());
  auto frames = virep::teach::Simulate(scene->scene, *demo, every);
  if (!frames.ok()) return Fail(frames.status());
  if (Has(opts, "--json")) {
    std::cout << virep::io::SimulationToJson(*frames) << "\n";
  } else {
    const auto& f = frames->back();
    std::printf("sample %ld (t = %.3f s): %zu nodes, %d contacts, wrench on the gripper F = %s N, tau = %s N m\n",
                f.index, f.t, f.nodes.size(), f.contacts, Vec(f.wrench.force).c_str(),
                Vec(f.wrench.torque).c_str());
  }
  return kOk;
}

int SceneValidate(const std::vector<std::string>& args) {
  if (HasHelp(args) || args.empty()) {
    if (args.empty()) return Usage("scene validate needs a FILE", kSceneHelp);
    std::cout << kSceneHelp;
    return kOk;
  }
  std::string file;
  bool json = false;
  for (const auto& a : args) {
    if (a == "--json") {
      json = true;
    } else if (file.empty() && a.rfind("--", 0) != 0) {
      file = a;
    } else {
      return Usage("unknown argument \"" + a + "\"", kSceneHelp);
    }
  }
  if (file.empty()) return Usage("scene validate needs a FILE", kSceneHelp);
  auto scene = virep::io::ReadSceneFile(file);
  if (!scene.ok()) {
    if (json) {
      std::cout << "{\"valid\": false, \"error\": \"" << scene.status().message() << "\"}\n";
    }
    return Fail(scene.status());
  }
  const auto& s = scene->scene;
  if (json) {
    std::cout << "{\"valid\": true, \"name\": \"" << s.name() << "\", \"objects\": "
              << s.objects().size() << ", \"sha256\": \"" << scene->sha256 << "\"}\n";
  } else {
    std::printf("%s: valid scene \"%s\" (sha256 %s)\n", file.c_str(), s.name().c_str(),
                scene->sha256.c_str());
    for (const auto& o : s.objects()) {
      std::printf("  object %d %-28s group %-18s %zu faces, %zu edges, %zu vertices\n", o.id,
                  ("\"" + o.name + "\"").c_str(), o.group.empty() ? "-" : o.group.c_str(),
                  o.shape.faces().size(), o.shape.edges().size(), o.shape.vertices().size());
    }
    std::printf("  dlo: %s, length %.4f m, radius %.4f m, %d segment(s), grasp at %.4f m\n",
                s.dlo().model.c_str(), s.dlo().length, s.dlo().radius, s.dlo().segments,
                s.dlo().grasp);
  }
  return kOk;
}

bool ParseRange(const std::string& s, double* lo, double* hi) {
  const size_t colon = s.find(':');
  if (colon == std::string::npos) return false;
  try {
    size_t a = 0, b = 0;
    *lo = std::stod(s.substr(0, colon), &a);
    *hi = std::stod(s.substr(colon + 1), &b);
    return a == colon && b == s.size() - colon - 1 && std::isfinite(*lo) && std::isfinite(*hi) &&
           *lo >= 0 && *hi >= *lo;
  } catch (const std::exception&) {
    return false;
  }
}

int DemoTremor(const std::vector<std::string>& args) {
  if (HasHelp(args)) {
    std::cout << kTremorHelp;
    return kOk;
  }
  std::vector<std::pair<std::string, std::string>> opts;
  std::string error;
  if (!ParseOptions(args, {"--in", "--out", "--seed", "--amplitude-mm", "--frequency-hz", "--noise-mm"},
                    {}, &opts, &error)) {
    return Usage(error, kTremorHelp);
  }
  if (!Has(opts, "--in") || !Has(opts, "--out")) return Usage("--in and --out are required", kTremorHelp);
  virep::teach::TremorParams p;
  try {
    if (Has(opts, "--seed")) p.seed = std::stoull(Get(opts, "--seed"));
    if (Has(opts, "--noise-mm")) p.noise_sigma = std::stod(Get(opts, "--noise-mm")) * 1e-3;
  } catch (const std::exception&) {
    return Usage("--seed and --noise-mm take numbers", kTremorHelp);
  }
  if (!(p.noise_sigma >= 0) || !std::isfinite(p.noise_sigma)) return Usage("bad --noise-mm", kTremorHelp);
  if (Has(opts, "--amplitude-mm")) {
    if (!ParseRange(Get(opts, "--amplitude-mm"), &p.min_amplitude, &p.max_amplitude)) {
      return Usage("--amplitude-mm takes LO:HI", kTremorHelp);
    }
    p.min_amplitude *= 1e-3;
    p.max_amplitude *= 1e-3;
  }
  if (Has(opts, "--frequency-hz") &&
      !ParseRange(Get(opts, "--frequency-hz"), &p.min_frequency, &p.max_frequency)) {
    return Usage("--frequency-hz takes LO:HI", kTremorHelp);
  }
  auto demo = virep::io::ReadDemoFile(Get(opts, "--in"));
  if (!demo.ok()) return Fail(demo.status());
  const auto noisy = virep::teach::AddTremor(*demo, p);
  std::ofstream out(Get(opts, "--out"), std::ios::binary);
  out << virep::io::WriteDemoCsv(noisy);
  if (!out) return Fail(Status::Internal("cannot write " + Get(opts, "--out")));
  return kOk;
}

int Main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return Usage("missing command", kMainHelp);
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::cout << kMainHelp;
    return kOk;
  }
  if (cmd == "--version" || cmd == "version") {
    std::cout << "virep " << virep::program::kGeneratorVersion << "\n";
    return kOk;
  }
  if (cmd == "analyze") return Analyze(rest);
  if (cmd == "simulate") return Simulate(rest);
  if (cmd == "archive") return virep::cli::ArchiveMain(rest);
  if (cmd == "program") return virep::cli::ProgramMain(rest);
  if (cmd == "scene") {
    if (rest.empty() || rest[0] == "--help" || rest[0] == "-h") {
      if (rest.empty()) return Usage("scene needs a subcommand", kSceneHelp);
      std::cout << kSceneHelp;
      return kOk;
    }
    if (rest[0] == "validate") return SceneValidate({rest.begin() + 1, rest.end()});
    return Usage("unknown scene subcommand \"" + rest[0] + "\"", kSceneHelp);
  }
  if (cmd == "demo") {
    if (rest.empty() || rest[0] == "--help" || rest[0] == "-h") {
      if (rest.empty()) return Usage("demo needs a subcommand", kTremorHelp);
      std::cout << kTremorHelp;
      return kOk;
    }
    if (rest[0] == "tremor") return DemoTremor({rest.begin() + 1, rest.end()});
    return Usage("unknown demo subcommand \"" + rest[0] + "\"", kTremorHelp);
  }
  return Usage("unknown command \"" + cmd + "\"", kMainHelp);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "virep: internal error: " << e.what() << "\n";
    return kRuntime;
  }
}
