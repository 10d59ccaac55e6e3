#include "client/cli/archive_cmd.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>

#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "storage/archive.h"
#include "storage/archive_json.h"
#include "storage/sqlite/sqlite_store.h"

namespace virep::cli {

namespace {

using storage::Store;

constexpr int kOk = 0, kRuntime = 1, kUsage = 2;

const char* kHelp = R"(Usage: virep archive [--db FILE] <command> [options]

The archive of demonstrations and program versions (SQLite). Default database:
$XDG_DATA_HOME/virep/archive.db (or ~/.local/share/virep/archive.db).

Commands:
  list [--scene NAME|SHA] [--operator NAME] [--status recording|complete|interrupted]
       [--tag TAG] [--since DATE] [--until DATE] [--json]
                        list demonstrations (DATE: YYYY-MM-DD (UTC) or unix seconds)
  show ID [--json]      metadata, runs (as in the paper's Table 1) and programs
  export ID [--format csv|json] [--out FILE]
                        the demonstration as CSV (device pose, grip, proxy pose, wrench,
                        state) or JSON (show --json)
  import FILE.csv --scene SCENE.json [--operator NAME] [--notes TEXT] [--tag TAG]...
                        store and analyse a demonstration (program version 1)
  reanalyze ID [--delta-on M] [--delta-off M] [--theta-n DEG] [--flicker-window S]
                        a new program version from the stored samples (lineage kept)
  delete ID [--yes]     delete a demonstration (refused while a program is released)
  program list [--demo ID] [--json] | program show ID | program status ID STATUS
                        program versions; STATUS: draft validated approved released retired

Common: --progress prints progress of long operations to stderr (automatic on a terminal).
Exit codes: 0 success, 1 runtime failure, 2 bad usage, bad input or unknown id.
)";

struct Args {
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> options;
  std::string error;
  bool Has(const std::string& k) const {
    for (const auto& [key, v] : options) if (key == k) return true;
    return false;
  }
  std::string Get(const std::string& k) const {
    for (const auto& [key, v] : options) if (key == k) return v;
    return "";
  }
  std::vector<std::string> All(const std::string& k) const {
    std::vector<std::string> out;
    for (const auto& [key, v] : options) if (key == k) out.push_back(v);
    return out;
  }
};

Args Parse(const std::vector<std::string>& in) {
  static const std::vector<std::string> kFlags = {"--json", "--yes", "--progress", "--help", "-h"};
  Args a;
  for (size_t i = 0; i < in.size(); ++i) {
    const std::string& s = in[i];
    if (s.rfind("--", 0) == 0 || s == "-h") {
      if (std::find(kFlags.begin(), kFlags.end(), s) != kFlags.end()) {
        a.options.push_back({s, ""});
      } else if (i + 1 < in.size()) {
        a.options.push_back({s, in[++i]});
      } else {
        a.error = s + " needs a value";
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

FILE* g_out = stdout;  // Where the commands print; the server captures it for remote calls.
FILE* g_err = stderr;
void Out(const std::string& s) { std::fwrite(s.data(), 1, s.size(), g_out); }
void Err(const std::string& s) { std::fwrite(s.data(), 1, s.size(), g_err); }

int Fail(const Status& s) {
  Err("virep: " + s.message() + "\n");
  switch (s.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kNotFound:
      return kUsage;
    case StatusCode::kCorruption:
    case StatusCode::kIoError:
    case StatusCode::kUnavailable:
      return kUsage;  // The database given is unusable: bad input from the user's side.
    default:
      return kRuntime;
  }
}
int Usage(const std::string& msg) {
  Err("virep: " + msg + "\n(see virep archive --help)\n");
  return kUsage;
}

std::string DefaultDb() {
  std::string dir;
  if (const char* x = std::getenv("XDG_DATA_HOME"); x && *x) {
    dir = x;
  } else if (const char* h = std::getenv("HOME"); h && *h) {
    dir = std::string(h) + "/.local/share";
  } else {
    return "virep-archive.db";
  }
  dir += "/virep";
  // mkdir -p of the last two levels is enough for the XDG layout.
  ::mkdir(dir.substr(0, dir.rfind('/')).c_str(), 0755);
  ::mkdir(dir.c_str(), 0755);
  return dir + "/archive.db";
}

bool ParseId(const std::string& s, std::int64_t* id) {
  if (s.empty() || s.size() > 18) return false;
  for (char c : s) if (c < '0' || c > '9') return false;
  *id = std::stoll(s);
  return true;
}

std::optional<double> ParseDate(const std::string& s) {
  int y, m, d;
  char tail;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &tail) == 3) {
    std::tm tm{};
    tm.tm_year = y - 1900;
    tm.tm_mon = m - 1;
    tm.tm_mday = d;
    return static_cast<double>(timegm(&tm));
  }
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end && *end == '\0' && std::isfinite(v)) return v;
  return std::nullopt;
}

std::string Date(double unix_s) {
  const std::time_t t = static_cast<std::time_t>(unix_s);
  char buf[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

// Prints bytes exactly as stored (quotes, NUL bytes, invalid UTF-8 included).
void Raw(const std::string& s) { Out(s); }

storage::Progress MakeProgress(const Args& a, const char* what) {
  if (!a.Has("--progress") && !::isatty(2)) return {};
  return [what](std::int64_t done, std::int64_t total) {
    std::fprintf(stderr, "%s: %lld/%lld samples (%.0f%%)\n", what, static_cast<long long>(done),
                 static_cast<long long>(total), total > 0 ? 100.0 * done / total : 100.0);
  };
}

Result<std::unique_ptr<Store>> Open(const Args& a) {
  const std::string path = a.Has("--db") ? a.Get("--db") : DefaultDb();
  // An in-memory or nameless database would "store" and lose everything at exit.
  if (path.empty() || path == ":memory:" || path.rfind("file:", 0) == 0) {
    return Status::InvalidArgument("--db must name an archive file, got \"" + path.substr(0, 60) + "\"");
  }
  return storage::OpenSqliteStore(path);
}

int List(Store& store, const Args& a) {
  storage::DemoFilter f;
  if (a.Has("--scene")) f.scene = a.Get("--scene");
  if (a.Has("--operator")) f.operator_name = a.Get("--operator");
  if (a.Has("--tag")) f.tag = a.Get("--tag");
  if (a.Has("--status")) {
    f.status = storage::ParseDemoStatus(a.Get("--status"));
    if (!f.status) return Usage("--status must be recording, complete or interrupted");
  }
  for (const char* key : {"--since", "--until"}) {
    if (!a.Has(key)) continue;
    auto d = ParseDate(a.Get(key));
    if (!d) return Usage(std::string(key) + " takes YYYY-MM-DD or unix seconds");
    (std::string(key) == "--since" ? f.since : f.until) = d;
  }
  auto demos = store.ListDemonstrations(f);
  if (!demos.ok()) return Fail(demos.status());
  if (a.Has("--json")) {
    Out(storage::DemoListToJson(*demos) + "\n");
    return kOk;
  }
  std::fprintf(g_out, "%6s  %-19s  %-11s  %8s  %-16s  %s\n", "id", "started (UTC)", "status", "samples", "scene", "operator");
  for (const auto& d : *demos) {
    std::fprintf(g_out, "%6lld  %-19s  %-11s  %8lld  %-16s  ", static_cast<long long>(d.id), Date(d.started).c_str(),
                storage::ToString(d.status), static_cast<long long>(d.num_samples), d.scene_name.c_str());
    Raw(d.operator_name);
    std::fprintf(g_out, "\n");
  }
  return kOk;
}

int Show(Store& store, std::int64_t id, const Args& a) {
  auto d = store.GetDemonstration(id);
  if (!d.ok()) return Fail(d.status());
  auto runs = store.GetRuns(id);
  if (!runs.ok()) return Fail(runs.status());
  auto programs = store.ListPrograms(id);
  if (!programs.ok()) return Fail(programs.status());
  if (a.Has("--json")) {
    Out(storage::DemoShowToJson(*d, *runs, *programs) + "\n");
    return kOk;
  }
  std::fprintf(g_out, "demonstration %lld\n  scene      %s (sha256 %s)\n  operator   ", static_cast<long long>(d->id),
              d->scene_name.c_str(), d->scene_sha256.c_str());
  Raw(d->operator_name);
  std::fprintf(g_out, "\n  started    %s UTC\n  status     %s\n  samples    %lld\n  source     ", Date(d->started).c_str(),
              storage::ToString(d->status), static_cast<long long>(d->num_samples));
  Raw(d->source);
  std::fprintf(g_out, "\n  notes      ");
  Raw(d->notes);
  std::fprintf(g_out, "\n  tags       ");
  for (size_t i = 0; i < d->tags.size(); ++i) {
    if (i) std::fprintf(g_out, ", ");
    Raw(d->tags[i]);
  }
  std::fprintf(g_out, "\n\nContact states (first and last index of each run, as in Table 1)\n");
  std::fprintf(g_out, "  %8s  %8s  %-6s  %s\n", "first", "last", "stable", "state");
  for (const auto& r : *runs) {
    std::fprintf(g_out, "  %8lld  %8lld  %-6s  %s\n", static_cast<long long>(r.first), static_cast<long long>(r.last),
                r.stable ? "yes" : "no", r.state.c_str());
  }
  std::fprintf(g_out, "\nPrograms\n  %6s  %7s  %-9s  %6s  %s\n", "id", "version", "status", "parent", "sha256");
  for (const auto& p : *programs) {
    std::fprintf(g_out, "  %6lld  %7d  %-9s  %6s  %s\n", static_cast<long long>(p.id), p.version, storage::ToString(p.status),
                p.parent_id ? std::to_string(*p.parent_id).c_str() : "-", p.sha256.c_str());
  }
  return kOk;
}

int Export(Store& store, std::int64_t id, const Args& a) {
  const std::string format = a.Has("--format") ? a.Get("--format") : "csv";
  std::string text;
  if (format == "csv") {
    auto csv = storage::ExportCsv(store, id, MakeProgress(a, "export"));
    if (!csv.ok()) return Fail(csv.status());
    text = *std::move(csv);
  } else if (format == "json") {
    auto d = store.GetDemonstration(id);
    if (!d.ok()) return Fail(d.status());
    auto runs = store.GetRuns(id);
    auto programs = store.ListPrograms(id);
    if (!runs.ok() || !programs.ok()) return Fail(runs.ok() ? programs.status() : runs.status());
    text = storage::DemoShowToJson(*d, *runs, *programs) + "\n";
  } else {
    return Usage("--format must be csv or json");
  }
  if (a.Has("--out")) {
    std::ofstream out(a.Get("--out"), std::ios::binary);
    out << text;
    if (!out) return Fail(Status::IoError("cannot write " + a.Get("--out")));
  } else {
    Raw(text);
  }
  return kOk;
}

bool ParsePositive(const Args& a, const char* key, double scale, double* out, std::string* error) {
  if (!a.Has(key)) return true;
  char* end = nullptr;
  const double v = std::strtod(a.Get(key).c_str(), &end);
  if (!end || *end != '\0' || !std::isfinite(v) || v < 0) {
    *error = std::string(key) + " takes a non-negative number";
    return false;
  }
  *out = v * scale;
  return true;
}

Result<teach::PipelineParams> Params(const Args& a) {
  teach::PipelineParams p;
  std::string error;
  if (!ParsePositive(a, "--delta-on", 1.0, &p.contact.delta_on, &error) ||
      !ParsePositive(a, "--delta-off", 1.0, &p.contact.delta_off, &error) ||
      !ParsePositive(a, "--theta-n", M_PI / 180.0, &p.contact.theta_n, &error) ||
      !ParsePositive(a, "--flicker-window", 1.0, &p.flicker_window, &error)) {
    return Status::InvalidArgument(error);
  }
  if (p.contact.delta_off < p.contact.delta_on) {
    return Status::InvalidArgument("--delta-off must not be below --delta-on");
  }
  return p;
}

void PrintRuns(const teach::AnalysisResult& r) {
  for (const auto& run : r.runs) {
    std::fprintf(g_out, "  %8ld  %8ld  %s\n", run.first, run.last, run.state.ToString().c_str());
  }
}

int Import(Store& store, const std::string& file, const Args& a) {
  if (!a.Has("--scene")) return Usage("import needs --scene SCENE.json");
  auto scene = io::ReadSceneFile(a.Get("--scene"));
  if (!scene.ok()) return Fail(scene.status());
  auto demo = io::ReadDemoFile(file);
  if (!demo.ok()) return Fail(demo.status());
  auto params = Params(a);
  if (!params.ok()) return Fail(params.status());
  storage::ImportOptions o;
  o.operator_name = a.Get("--operator");
  o.notes = a.Get("--notes");
  o.tags = a.All("--tag");
  o.source = file;
  auto r = storage::ImportDemonstration(store, *scene, *demo, o, *params, MakeProgress(a, "import"));
  if (!r.ok()) return Fail(r.status());
  if (a.Has("--json")) {
    std::fprintf(g_out, "{\"demonstration\": %lld, \"program\": %lld, \"samples\": %ld, \"runs\": %zu}\n",
                static_cast<long long>(r->demonstration_id), static_cast<long long>(r->program_id),
                r->analysis.samples, r->analysis.runs.size());
  } else {
    std::fprintf(g_out, "imported demonstration %lld (%ld samples), program %lld (version 1)\n",
                static_cast<long long>(r->demonstration_id), r->analysis.samples,
                static_cast<long long>(r->program_id));
    PrintRuns(r->analysis);
  }
  return kOk;
}

int Reanalyze(Store& store, std::int64_t id, const Args& a) {
  auto params = Params(a);
  if (!params.ok()) return Fail(params.status());
  auto r = storage::Reanalyze(store, id, *params, MakeProgress(a, "reanalyze"));
  if (!r.ok()) return Fail(r.status());
  auto p = store.GetProgram(r->program_id);
  if (!p.ok()) return Fail(p.status());
  std::fprintf(g_out, "demonstration %lld: program %lld (version %d, parent %s)\n", static_cast<long long>(id),
              static_cast<long long>(p->id), p->version,
              p->parent_id ? std::to_string(*p->parent_id).c_str() : "-");
  PrintRuns(r->analysis);
  return kOk;
}

int Delete(Store& store, std::int64_t id, const Args& a) {
  auto d = store.GetDemonstration(id);
  if (!d.ok()) return Fail(d.status());
  if (!a.Has("--yes")) {
    if (!::isatty(0)) return Usage("delete asks for confirmation; pass --yes when not on a terminal");
    std::fprintf(stderr, "delete demonstration %lld (%lld samples) and its programs? [y/N] ",
                 static_cast<long long>(id), static_cast<long long>(d->num_samples));
    std::string answer;
    std::getline(std::cin, answer);
    if (answer != "y" && answer != "Y" && answer != "yes") {
      std::fprintf(stderr, "not deleted\n");
      return kOk;
    }
  }
  if (Status s = store.DeleteDemonstration(id); !s.ok()) return Fail(s);
  std::fprintf(g_out, "deleted demonstration %lld\n", static_cast<long long>(id));
  return kOk;
}

int Program(Store& store, const Args& a) {
  const auto& pos = a.positional;  // pos[0] == "program"
  if (pos.size() < 2) return Usage("program needs list, show or status");
  if (pos[1] == "list") {
    std::optional<std::int64_t> demo;
    if (a.Has("--demo")) {
      std::int64_t v;
      if (!ParseId(a.Get("--demo"), &v)) return Usage("--demo takes an id");
      demo = v;
    }
    auto programs = store.ListPrograms(demo);
    if (!programs.ok()) return Fail(programs.status());
    if (a.Has("--json")) {
      Out(storage::ProgramListToJson(*programs) + "\n");
      return kOk;
    }
    std::fprintf(g_out, "%6s  %6s  %7s  %-9s  %6s  %-19s  %s\n", "id", "demo", "version", "status", "parent",
                "created (UTC)", "generator");
    for (const auto& p : *programs) {
      std::fprintf(g_out, "%6lld  %6lld  %7d  %-9s  %6s  %-19s  %s\n", static_cast<long long>(p.id),
                  static_cast<long long>(p.demonstration_id), p.version, storage::ToString(p.status),
                  p.parent_id ? std::to_string(*p.parent_id).c_str() : "-", Date(p.created).c_str(),
                  p.generator_version.c_str());
    }
    return kOk;
  }
  std::int64_t id;
  if (pos.size() < 3 || !ParseId(pos[2], &id)) return Usage("program " + pos[1] + " needs an ID");
  if (pos[1] == "show") {
    auto p = store.GetProgram(id);
    if (!p.ok()) return Fail(p.status());
    Out(storage::ProgramShowToJson(*p) + "\n");
    return kOk;
  }
  if (pos[1] == "status") {
    if (pos.size() < 4) return Usage("program status needs ID STATUS");
    auto st = storage::ParseProgramStatus(pos[3]);
    if (!st) return Usage("STATUS must be draft, validated, approved, released or retired");
    if (Status s = store.SetProgramStatus(id, *st); !s.ok()) return Fail(s);
    std::fprintf(g_out, "program %lld: %s\n", static_cast<long long>(id), storage::ToString(*st));
    return kOk;
  }
  return Usage("unknown program command \"" + pos[1] + "\"");
}

}  // namespace

int RunArchiveCommand(const std::vector<std::string>& raw, FILE* out, FILE* err) {
  g_out = out;
  g_err = err;
  struct Restore {
    ~Restore() {
      g_out = stdout;
      g_err = stderr;
    }
  } restore;
  const Args a = Parse(raw);
  if (a.Has("--help") || a.Has("-h")) {
    Out(kHelp);
    return kOk;
  }
  if (!a.error.empty()) return Usage(a.error);
  if (a.positional.empty()) return Usage("archive needs a command");
  const std::string& cmd = a.positional[0];
  static const std::vector<std::string> kCommands = {"list", "show", "export", "import", "reanalyze", "delete", "program"};
  if (std::find(kCommands.begin(), kCommands.end(), cmd) == kCommands.end()) {
    return Usage("unknown archive command \"" + cmd + "\"");
  }
  std::int64_t id = 0;
  const bool needs_id = cmd == "show" || cmd == "export" || cmd == "reanalyze" || cmd == "delete";
  if (needs_id && (a.positional.size() < 2 || !ParseId(a.positional[1], &id))) {
    return Usage(cmd + " needs a demonstration ID");
  }
  if (cmd == "import" && a.positional.size() < 2) return Usage("import needs a FILE");
  auto store = Open(a);
  if (!store.ok()) return Fail(store.status());
  if (cmd == "list") return List(**store, a);
  if (cmd == "show") return Show(**store, id, a);
  if (cmd == "export") return Export(**store, id, a);
  if (cmd == "import") return Import(**store, a.positional[1], a);
  if (cmd == "reanalyze") return Reanalyze(**store, id, a);
  if (cmd == "delete") return Delete(**store, id, a);
  return Program(**store, a);
}

int ArchiveMain(const std::vector<std::string>& raw) {
  const auto server = std::find(raw.begin(), raw.end(), "--server");
  if (server == raw.end()) return RunArchiveCommand(raw, stdout, stderr);
  if (server + 1 == raw.end()) return Usage("--server needs a DDS domain id");
  int domain = -1;
  const std::string& d = *(server + 1);
  const auto [end, ec] = std::from_chars(d.data(), d.data() + d.size(), domain);
  if (ec != std::errc() || end != d.data() + d.size() || domain < 0 || domain > 232) {
    return Usage("--server takes a DDS domain id in [0, 232], got \"" + d.substr(0, 20) + "\"");
  }
  std::vector<std::string> args = {"archive"};
  args.insert(args.end(), raw.begin(), server);
  args.insert(args.end(), server + 2, raw.end());
  return RemoteArchive(args, domain);
}

int ProgramMain(const std::vector<std::string>& args) {
  std::vector<std::string> with = {"program"};
  with.insert(with.end(), args.begin(), args.end());
  return ArchiveMain(with);
}

}  // namespace virep::cli
