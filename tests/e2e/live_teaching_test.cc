// Live teaching end to end, real processes on loopback (no mock of DDS): virep-server with a
// SQLite file and virep-teach replaying the paper's demonstration. The stored demonstration,
// re-analysed, gives exactly the live session's runs and program; the live runs have the states
// of `virep analyze` on the original CSV, their boundaries within a few samples.
#include <sched.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "common/contact/state.h"
#include "common/io/demo_csv.h"
#include "common/io/file.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "storage/archive.h"
#include "storage/sqlite/sqlite_store.h"
#include "server/scheduling.h"
#include "tests/e2e/process.h"
#include "tests/utilities/fake_spacenavd.h"
#include "tests/utilities/paper_demo.h"
#include "tests/utilities/temp_files.h"

namespace virep {
namespace {

using testing::Process;

// Live run boundaries, mapped back onto the CSV's rows through the recorded device pose, may
// differ from the off-line ones by this many samples: the server holds the latest pose, so at a
// scheduling hiccup a pose is used once more or once less, and the first pose of a state change
// may fall on either side.
constexpr long kBoundaryTolerance = 30;
// Live sample indices drift from the CSV's by the poses held or superseded (a few per second
// under load); the mapping searches this far.
constexpr long kDriftSearch = 1500;

// The CSV row whose device position is nearest to the live sample's, near the same index.
long CsvRowOf(const teach::Demonstration& csv, const Eigen::Vector3d& p, long near) {
  long best = near;
  double best_d = 1e9;
  const long n = static_cast<long>(csv.samples.size());
  for (long j = std::max(0L, near - kDriftSearch); j < std::min(n, near + kDriftSearch); ++j) {
    const double d = (csv.samples[j].X_WD.translation() - p).norm();
    if (d < best_d) {
      best_d = d;
      best = j;
    }
  }
  return best;
}

std::string Domain(int offset) { return std::to_string(100 + (::getpid() + 11 * offset) % 100); }

struct Live {
  std::string db;
  std::unique_ptr<Process> server;
};

// The /proc/PID/task/TID directories of a process's threads whose names start with `prefix`
// (the session loops: `virep-tick-N`).
std::vector<std::filesystem::path> ThreadDirs(pid_t pid, const std::string& prefix) {
  std::vector<std::filesystem::path> dirs;
  for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string name;
    if (std::getline(comm, name) && name.rfind(prefix, 0) == 0) dirs.push_back(task.path());
  }
  return dirs;
}

// The scheduler slices (ns) of those threads, from the kernel's sched file ("se.slice"; empty
// where the kernel does not show it).
std::vector<long> ThreadSlices(pid_t pid, const std::string& prefix) {
  std::vector<long> slices;
  for (const auto& dir : ThreadDirs(pid, prefix)) {
    std::ifstream sched(dir / "sched");
    for (std::string line; std::getline(sched, line);) {
      if (line.rfind("se.slice", 0) == 0) slices.push_back(std::stol(line.substr(line.find(':') + 1)));
    }
  }
  return slices;
}

Live StartServer(const std::string& name, const std::string& domain, const std::vector<std::string>& extra = {}) {
  Live l;
  l.db = testing::FreshTempDb(name);
  std::vector<std::string> argv = {VIREP_SERVER, "--db", l.db, "--domain", domain};
  argv.insert(argv.end(), extra.begin(), extra.end());
  testing::AddSanitizerBudget(&argv);
  l.server = std::make_unique<Process>(argv, l.db + ".server.log");
  EXPECT_TRUE(l.server->WaitFor("virep-server ready", 20)) << l.server->Output();
  return l;
}

// The loop's ticks and its waits that polled for the pose, summed over the demonstrations the
// server's log reports.
struct PolledWaits {
  long ticks{0}, polled{0};
  int demonstrations{0};
};
PolledWaits PolledWaitsOf(const std::string& log) {
  PolledWaits w;
  const std::string key = "late ticks ";
  for (size_t at = log.find(key); at != std::string::npos; at = log.find(key, at + 1)) {
    long late = 0, ticks = 0, stalls = 0, polled = 0;
    if (std::sscanf(log.c_str() + at, "late ticks %ld of %ld, stalls %ld, polled waits %ld", &late, &ticks, &stalls,
                    &polled) != 4) {
      continue;
    }
    w.ticks += ticks;
    w.polled += polled;
    ++w.demonstrations;
  }
  return w;
}

// Stops the server (SIGTERM, a clean exit) and opens its archive, which must hold exactly one
// complete demonstration by `operator_name`; *id is that demonstration's (-1 if not).
std::unique_ptr<storage::Store> StopAndOpenArchive(Live* live, const std::string& operator_name, std::int64_t* id) {
  *id = -1;
  live->server->Signal(SIGTERM);
  EXPECT_EQ(live->server->Wait(20), 0) << live->server->Output();
  auto store = storage::OpenSqliteStore(live->db).value();
  const auto demos = store->ListDemonstrations({}).value();
  EXPECT_EQ(demos.size(), 1u);
  if (demos.size() != 1) return store;
  EXPECT_EQ(demos[0].status, storage::DemoStatus::kComplete);
  EXPECT_EQ(demos[0].operator_name, operator_name);
  *id = demos[0].id;
  return store;
}

// Bit for bit: re-analysing the stored samples (default parameters; the coupling is the one
// recorded with the demonstration) gives the live runs and the same program IR.
void ExpectReanalysisIsTheLiveResult(storage::Store& store, std::int64_t id) {
  const auto live_runs = store.GetRuns(id).value();
  const std::string live_sha = store.ListPrograms(id).value().at(0).sha256;
  auto re = storage::Reanalyze(store, id, {});
  ASSERT_TRUE(re.ok()) << re.status().ToString();
  ASSERT_EQ(re->analysis.runs.size(), live_runs.size());
  for (size_t i = 0; i < live_runs.size(); ++i) {
    EXPECT_EQ(re->analysis.runs[i].first, live_runs[i].first) << i;
    EXPECT_EQ(re->analysis.runs[i].last, live_runs[i].last) << i;
    EXPECT_EQ(re->analysis.runs[i].state.ToString(), live_runs[i].state) << i;
  }
  EXPECT_EQ(store.GetProgram(re->program_id).value().sha256, live_sha);
}

GTEST_TEST(LiveTeachingTest, PaperDemonstrationTaughtLiveEqualsItsReanalysisAndTheOfflineAnalysis) {
  const std::string domain = Domain(0);
  Live live = StartServer("live-paper", domain, {"--spin-sessions", "-1"});
  const std::string scene = testing::SourcePath("deploy/scenes/paper-fig4.json");
  const std::string csv = testing::SourcePath("deploy/demos/paper-fig4.csv");
  Process teach({VIREP_TEACH, "--device", "replay:" + csv, "--scene", scene, "--domain", domain, "--operator", "ada",
                 "--view-port", "0"},
                live.db + ".teach.log");
  // The session's loop thread runs on the short scheduler slice it asked for (the kernel keeps
  // it from Linux 6.12 on and shows it where it has scheduler debugging).
  ASSERT_TRUE(live.server->WaitFor("recording", 30)) << live.server->Output();
  if (server::KernelTakesCustomSlices() && !ThreadSlices(::getpid(), "").empty()) {
    const std::vector<long> slices = ThreadSlices(live.server->pid(), "virep-tick-");
    ASSERT_EQ(slices.size(), 1u) << "one session, one loop thread";
    EXPECT_EQ(slices[0], std::chrono::nanoseconds(server::kTickSlice).count());
  }
  ASSERT_EQ(teach.Wait(90), 0) << teach.Output() << live.server->Output();
  EXPECT_NE(teach.Output().find("V/F,1 & E/F,2 & E/F,5"), std::string::npos) << teach.Output();
  std::int64_t id = -1;
  auto store = StopAndOpenArchive(&live, "ada", &id);
  ASSERT_GE(id, 0);
  // Asked to (--spin-sessions -1), alone on a server with a spare core, the session's loop polls
  // for its poses (spin mode).
  // It polls when it wakes before the pose: a sanitized build wakes later, so fewer of its
  // waits poll (8 % of the ticks seen under ASan, 37-76 % optimised; never is the rule broken).
  const PolledWaits waits = PolledWaitsOf(live.server->Output());
  ASSERT_EQ(waits.demonstrations, 1) << live.server->Output();
  if (std::thread::hardware_concurrency() >= 2) {
    EXPECT_GT(waits.polled, waits.ticks / (10 * testing::TimingSlack())) << live.server->Output();
  }
  const auto live_runs = store->GetRuns(id).value();
  ExpectReanalysisIsTheLiveResult(*store, id);

  // Against the off-line analysis of the original file: same states, boundaries close once the
  // live samples are mapped back onto the file's rows.
  const auto loaded = io::ReadSceneFile(scene).value();
  const teach::Demonstration original = io::ReadDemoFile(csv).value();
  const auto offline = teach::Analyze(loaded.scene, loaded.sha256, original, {}).value();
  const std::vector<storage::SampleRow> samples = store->GetSamples(id).value();
  ASSERT_EQ(offline.runs.size(), live_runs.size());
  for (size_t i = 0; i < live_runs.size(); ++i) {
    EXPECT_EQ(offline.runs[i].state.ToString(), live_runs[i].state) << i;
    const auto& d = samples.at(live_runs[i].first).device;
    const long row = CsvRowOf(original, {d[0], d[1], d[2]}, live_runs[i].first);
    EXPECT_NEAR(offline.runs[i].first, row, kBoundaryTolerance) << i << " (live index " << live_runs[i].first << ")";
  }
}

// The non-strict rule for a starved session: same first and last state, every off-line state in
// order (a subsequence of the live ones), and a live state the off-line analysis did not see
// touches only objects the off-line states touch (a jerked cable may touch again what it is
// leaving, never anything else).
void ExpectOfflineStatesWithRetouches(const std::vector<std::string>& live, const std::vector<std::string>& offline,
                                      long id) {
  ASSERT_FALSE(live.empty());
  EXPECT_EQ(live.front(), offline.front()) << id;
  EXPECT_EQ(live.back(), offline.back()) << id;
  size_t next = 0;
  for (const auto& st : live) {
    if (next < offline.size() && st == offline[next]) ++next;
  }
  EXPECT_EQ(next, offline.size()) << id << ": off-line state " << (next < offline.size() ? offline[next] : "")
                                  << " missing or out of order live";
  std::set<int> touched;
  for (const auto& st : offline) {
    const contact::CompositeState parsed = contact::ParseState(st).value();
    for (const auto& k : parsed.items()) touched.insert(k.object_id);
  }
  for (const auto& st : live) {
    auto parsed = contact::ParseState(st);
    ASSERT_TRUE(parsed.ok()) << st;
    for (const auto& k : parsed->items()) EXPECT_TRUE(touched.count(k.object_id)) << id << ": live state " << st;
  }
}

// Several stations teach at once on different scenes (rigid proxy and elastic cable), each
// replaying the first 3 s of the paper demonstration (its next event is 1 s later): every
// demonstration is complete, its
// re-analysis equals its live result, and its states are the off-line analysis's.
// `strict`: the live states equal the off-line ones. With many stations on two cores, stations
// and loops are starved now and then, poses are held or skipped, and an elastic cable jerked
// that way may touch again what it is leaving (seen under ASan: a V/F,7 touch of the block the
// cable had just left): then ExpectOfflineStatesWithRetouches applies (the live result still
// equals its re-analysis exactly). No station is sent another session's force.
void ConcurrentSessions(int n, const std::string& name, int domain_offset, bool strict) {
  const std::string domain = Domain(domain_offset);
  // Correctness of concurrent sessions, not detection of dead stations: a station starved for
  // a moment on two loaded cores must not be declared dead; nor refused by the CPU budget (a
  // sanitizer build's steps cost several times a release build's).
  Live live = StartServer(name, domain, {"--max-sessions", "16", "--silence-timeout", "2", "--cpu-budget", "0"});
  const std::string csv_in = testing::SourcePath("deploy/demos/paper-fig4.csv");
  const std::string text = io::ReadFile(csv_in, 1 << 30).value();
  size_t cut = 0;
  for (int lines = 0; lines < 3001 && cut != std::string::npos; ++lines) cut = text.find('\n', cut + 1);
  const std::string csv = live.db + ".head.csv";
  std::ofstream(csv) << text.substr(0, cut + 1);
  const std::vector<std::string> scenes = {testing::SourcePath("deploy/scenes/paper-fig4.json"),
                                           testing::SourcePath("deploy/scenes/paper-fig4-elastic.json")};
  std::vector<std::unique_ptr<Process>> stations;
  for (int i = 0; i < n; ++i) {
    stations.push_back(std::make_unique<Process>(
        std::vector<std::string>{VIREP_TEACH, "--no-view", "--device", "replay:" + csv, "--scene", scenes[i % 2], "--domain", domain,
                                 "--quiet", "--operator", "station-" + std::to_string(i)},
        live.db + ".teach" + std::to_string(i) + ".log"));
  }
  for (auto& s : stations) {
    EXPECT_EQ(s->Wait(120), 0) << s->Output() << live.server->Output();
    // The server sends a station its own session's force only (the session filter).
    EXPECT_EQ(s->Output().find("of other sessions"), std::string::npos) << s->Output();
  }
  live.server->Signal(SIGTERM);
  ASSERT_EQ(live.server->Wait(30), 0) << live.server->Output();
  // More sessions than spare cores: the loops sleep on their poses (a session polls only while
  // it is alone on a 2-core server: before the next one opens, after the others closed).
  const PolledWaits waits = PolledWaitsOf(live.server->Output());
  EXPECT_EQ(waits.demonstrations, n) << live.server->Output();
  if (n >= 8) {
    EXPECT_LT(waits.polled, waits.ticks / 4) << live.server->Output();
  }
  auto store = storage::OpenSqliteStore(live.db).value();
  const std::vector<storage::DemoInfo> demos = store->ListDemonstrations({}).value();
  ASSERT_EQ(static_cast<int>(demos.size()), n);
  const teach::Demonstration head = io::ReadDemoFile(csv).value();
  for (const auto& info : demos) {
    EXPECT_EQ(info.status, storage::DemoStatus::kComplete) << info.id;
    const std::vector<storage::RunRow> runs = store->GetRuns(info.id).value();
    auto re = storage::Reanalyze(*store, info.id, {});
    ASSERT_TRUE(re.ok()) << re.status().ToString();
    ASSERT_EQ(re->analysis.runs.size(), runs.size()) << info.id;
    for (size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(re->analysis.runs[i].first, runs[i].first) << info.id;
    const std::string scene = info.scene_name == "paper-fig4" ? scenes[0] : scenes[1];
    const auto loaded = io::ReadSceneFile(scene).value();
    const auto offline = teach::Analyze(loaded.scene, loaded.sha256, head, {}).value();
    std::vector<std::string> live_states, offline_states;
    for (const auto& r : runs) live_states.push_back(r.state);
    for (const auto& r : offline.runs) offline_states.push_back(r.state.ToString());
    // The elastic cable leaves block 7 swinging within a millimetre of it: a pose held or
    // skipped live may make it touch once more, so only the rigid RLO is compared strictly.
    if (strict && info.scene_name == "paper-fig4") {
      EXPECT_EQ(live_states, offline_states) << info.id << " on " << info.scene_name;
      continue;
    }
    ExpectOfflineStatesWithRetouches(live_states, offline_states, info.id);
  }
}
GTEST_TEST(LiveTeachingTest, TwoConcurrentSessionsOnDifferentScenes) { ConcurrentSessions(2, "live-two", 1, true); }
GTEST_TEST(LiveTeachingTest, EightConcurrentSessionsOnDifferentScenes) {
  ConcurrentSessions(8, "live-eight", 2, false);
}

// A demonstration longer than the server allows (--max-demo-seconds 2 against the paper's
// 14 s) ends when the session is full: stored as complete with exactly its 2,000 samples,
// analysed, the station told (it prints the result and exits 0); re-analysing the stored
// samples gives the live result, so nothing past the limit was stored either.
GTEST_TEST(LiveTeachingTest, AFullSessionEndsTheDemonstrationThereAndStoresWhatItAnalysed) {
  const std::string csv = testing::SourcePath("deploy/demos/paper-fig4.csv");
  const std::string domain = Domain(4);
  Live live = StartServer("live-full", domain, {"--max-demo-seconds", "2"});
  Process teach({VIREP_TEACH, "--device", "replay:" + csv, "--scene", testing::SourcePath("deploy/scenes/paper-fig4.json"),
                 "--domain", domain, "--operator", "hal", "--no-view"},
                live.db + ".teach.log");
  ASSERT_EQ(teach.Wait(60), 0) << teach.Output() << live.server->Output();
  EXPECT_NE(teach.Output().find("the server ended the demonstration"), std::string::npos) << teach.Output();
  EXPECT_NE(teach.Output().find("filled the session (--max-demo-seconds 2): it ends after 2000 samples"),
            std::string::npos)
      << teach.Output();
  std::int64_t id = -1;
  auto store = StopAndOpenArchive(&live, "hal", &id);
  ASSERT_GE(id, 0);
  EXPECT_EQ(store->GetSamples(id).value().size(), 2000u);
  const auto live_runs = store->GetRuns(id).value();
  ASSERT_FALSE(live_runs.empty());
  EXPECT_EQ(live_runs.back().last, 1999);
  ExpectReanalysisIsTheLiveResult(*store, id);
}

// A station tells the server its device (--device-model, a data sheet): the session couples the
// cable to that device (a soft 150 N/m device rendering torque here), the demonstration records
// that coupling, and its re-analysis, with default parameters, simulates it again: the live runs
// and program, bit for bit. A device file that is no device stops the station before it connects.
GTEST_TEST(LiveTeachingTest, TheStationsDeviceModelSetsTheCouplingAndItsReanalysis) {
  const std::string domain = Domain(6);
  Live live = StartServer("live-device", domain, {"--max-demo-seconds", "2"});
  const std::string model = live.db + ".device.json";
  std::ofstream(model) << R"({"format": "virep-device/1", "name": "soft-test", "max_stiffness": 150,
                              "max_force": 6, "renders_torque": true, "max_rot_stiffness": 0.3})";
  const std::string csv = testing::SourcePath("deploy/demos/paper-fig4.csv");
  const std::string scene = testing::SourcePath("deploy/scenes/paper-fig4.json");
  Process teach({VIREP_TEACH, "--device", "replay:" + csv, "--device-model", model, "--scene", scene, "--domain", domain,
                 "--operator", "ida", "--no-view"},
                live.db + ".teach.log");
  ASSERT_EQ(teach.Wait(60), 0) << teach.Output() << live.server->Output();
  EXPECT_NE(teach.Output().find("coupled as soft-test (150 N/m, 6 N peak, torque)"), std::string::npos) << teach.Output();
  std::int64_t id = -1;
  auto store = StopAndOpenArchive(&live, "ida", &id);
  ASSERT_GE(id, 0);
  EXPECT_NE(live.server->Output().find("coupling 150 N/m"), std::string::npos) << live.server->Output();
  EXPECT_NE(live.server->Output().find("rotation 0.3 N m/rad (the station's device)"), std::string::npos);
  const storage::DemoInfo info = store->GetDemonstration(id).value();
  EXPECT_NE(info.parameters.find("\"coupling_stiffness\":150.0"), std::string::npos) << info.parameters;
  EXPECT_NE(info.parameters.find("\"coupling_rotation\":1.0"), std::string::npos) << info.parameters;
  const auto live_program = store->ListPrograms(id).value().at(0);
  EXPECT_NE(live_program.parameters.find("\"max_force\":6.0"), std::string::npos) << live_program.parameters;
  ExpectReanalysisIsTheLiveResult(*store, id);
  const auto live_runs = store->GetRuns(id).value();
  // The default coupling simulates these samples otherwise (so the check above can fail).
  const auto loaded = io::ReadSceneFile(scene).value();
  const auto with_default = teach::Analyze(loaded.scene, loaded.sha256, storage::LoadDemonstration(*store, id).value(), {});
  ASSERT_TRUE(with_default.ok());
  bool differs = with_default->runs.size() != live_runs.size();
  for (size_t i = 0; !differs && i < live_runs.size(); ++i) differs = with_default->runs[i].first != live_runs[i].first;
  EXPECT_TRUE(differs);

  std::ofstream(model) << R"({"format": "virep-device/1", "name": "slip", "max_stiffness": 2e6})";
  Process bad({VIREP_TEACH, "--device", "replay:" + csv, "--device-model", model, "--scene", scene, "--domain", domain,
               "--no-view"},
              live.db + ".teach-bad.log");
  EXPECT_EQ(bad.Wait(20), 2) << bad.Output();
  EXPECT_NE(bad.Output().find("$.max_stiffness is 2e+06"), std::string::npos) << bad.Output();
}

GTEST_TEST(LiveTeachingTest, TheServerRefusesADemonstrationLimitOutsideItsRange) {
  for (const char* seconds : {"0.5", "7201", "nan"}) {
    const std::string db = testing::FreshTempDb("live-limit");
    Process server({VIREP_SERVER, "--db", db, "--domain", Domain(5), "--max-demo-seconds", seconds}, db + ".log");
    EXPECT_EQ(server.Wait(20), 2) << seconds << ": " << server.Output();
    EXPECT_NE(server.Output().find("--max-demo-seconds"), std::string::npos) << server.Output();
  }
}

// The kernel grants slices of 0.1-100 ms: a request outside is a mistake, said at the start.
GTEST_TEST(LiveTeachingTest, TheServerRefusesATickSliceTheKernelWouldNotGrant) {
  for (const char* us : {"50", "100001", "-1", "nan"}) {
    const std::string db = testing::FreshTempDb("live-slice");
    Process server({VIREP_SERVER, "--db", db, "--domain", Domain(5), "--tick-slice", us}, db + ".log");
    EXPECT_EQ(server.Wait(20), 2) << us << ": " << server.Output();
    EXPECT_NE(server.Output().find("--tick-slice"), std::string::npos) << server.Output();
  }
}

// The scheduling policy and real-time priority of those threads, from their stat file (fields 40
// and 41, counted after the command's parentheses).
std::vector<server::ThreadPolicy> ThreadPolicies(pid_t pid, const std::string& prefix) {
  std::vector<server::ThreadPolicy> policies;
  for (const auto& dir : ThreadDirs(pid, prefix)) {
    std::ifstream in(dir / "stat");
    std::string stat;
    std::getline(in, stat);
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // from field 3 on
    std::vector<std::string> f{std::istream_iterator<std::string>(fields), {}};
    if (f.size() >= 39) policies.push_back({std::stoi(f[38]), std::stoi(f[37])});
  }
  return policies;
}

// --tick-priority: where the kernel grants it, every session's loop thread runs SCHED_FIFO at
// that priority and the demonstration is taught as usual; a server without the privilege
// (CAP_SYS_NICE dropped), without a CPU budget or asked to poll for poses refuses to start,
// saying why, instead of running the loops otherwise than asked.
GTEST_TEST(LiveTeachingTest, RealTimeTickThreadsWhereGrantedAndAClearRefusalOtherwise) {
  const std::string domain = Domain(6);
  const std::vector<std::string> rt = {"--tick-priority", "20", "--cpu-budget", "2"};
  if (server::CheckRealtimeAllowed(20).ok()) {
    std::vector<std::string> extra = rt;
    extra.insert(extra.end(), {"--max-demo-seconds", "2"});
    Live live = StartServer("live-rt", domain, extra);
    Process teach({VIREP_TEACH, "--device", "replay:" + testing::SourcePath("deploy/demos/paper-fig4.csv"), "--scene",
                   testing::SourcePath("deploy/scenes/paper-fig4.json"), "--domain", domain, "--operator", "rt",
                   "--no-view"},
                  live.db + ".teach.log");
    ASSERT_TRUE(live.server->WaitFor("recording", 30)) << live.server->Output();
    const auto policies = ThreadPolicies(live.server->pid(), "virep-tick-");
    ASSERT_EQ(policies.size(), 1u) << "one session, one loop thread";
    EXPECT_EQ(policies[0].policy, SCHED_FIFO);
    EXPECT_EQ(policies[0].priority, 20);
    // The server's other threads (DDS, requests, recorder) stay normal ones.
    const auto all = ThreadPolicies(live.server->pid(), "");
    EXPECT_EQ(std::count_if(all.begin(), all.end(), [](const server::ThreadPolicy& t) { return t.policy != SCHED_OTHER; }), 1);
    ASSERT_EQ(teach.Wait(60), 0) << teach.Output() << live.server->Output();
    std::int64_t id = -1;
    auto store = StopAndOpenArchive(&live, "rt", &id);
    ASSERT_GE(id, 0);
    EXPECT_EQ(store->GetSamples(id).value().size(), 2000u);
  }
  const std::string db = testing::FreshTempDb("live-rt-refused");
  std::vector<std::string> argv = {"/usr/bin/setpriv", "--bounding-set", "-sys_nice", "--inh-caps", "-sys_nice", VIREP_SERVER,
                                   "--db", db, "--domain", domain};
  argv.insert(argv.end(), rt.begin(), rt.end());
  Process unprivileged(argv, db + ".log");
  EXPECT_EQ(unprivileged.Wait(20), 1) << unprivileged.Output();
  EXPECT_NE(unprivileged.Output().find("--tick-priority 20: the kernel refuses SCHED_FIFO"), std::string::npos)
      << unprivileged.Output();
  EXPECT_NE(unprivileged.Output().find("CAP_SYS_NICE"), std::string::npos) << unprivileged.Output();
  Process unbudgeted({VIREP_SERVER, "--db", db, "--domain", domain, "--tick-priority", "20", "--cpu-budget", "0"},
                     db + ".log2");
  EXPECT_EQ(unbudgeted.Wait(20), 2) << unbudgeted.Output();
  EXPECT_NE(unbudgeted.Output().find("--tick-priority needs a CPU budget"), std::string::npos) << unbudgeted.Output();
  Process polling({VIREP_SERVER, "--db", db, "--domain", domain, "--tick-priority", "20", "--cpu-budget", "2",
                   "--spin-sessions", "-1"},
                  db + ".log4");
  EXPECT_EQ(polling.Wait(20), 2) << polling.Output();
  EXPECT_NE(polling.Output().find("--tick-priority and --spin-sessions exclude each other"), std::string::npos)
      << polling.Output();
  for (const char* p : {"99", "-1"}) {
    Process out_of_range({VIREP_SERVER, "--db", db, "--domain", domain, "--tick-priority", p}, db + ".log3");
    EXPECT_EQ(out_of_range.Wait(20), 2) << p << ": " << out_of_range.Output();
    EXPECT_NE(out_of_range.Output().find("--tick-priority"), std::string::npos) << out_of_range.Output();
  }
}

#ifdef VIREP_HAVE_SPNAV
// Teaching with a SpaceMouse: virep-teach reads the puck through libspnav from a spacenavd
// stand-in ($SPNAV_SOCKET); pushed up at half deflection (0.04 m/s) for 0.6 s, the RLO lying
// on block 7 lifts off (E/F,7 -> N); Ctrl-C at the station stops and stores the demonstration.
GTEST_TEST(LiveTeachingTest, ASpaceMouseLiftsTheRloOffTheBlockAndCtrlCStoresTheDemonstration) {
  const std::string domain = Domain(3);
  Live live = StartServer("live-spacemouse", domain);
  testing::FakeSpacenavd daemon("spnav-e2e");
  ASSERT_EQ(setenv("SPNAV_SOCKET", daemon.path().c_str(), 1), 0);
  Process teach({VIREP_TEACH, "--device", "spacemouse", "--scene", testing::SourcePath("deploy/scenes/paper-fig4.json"),
                 "--domain", domain, "--operator", "grace", "--no-view"},
                live.db + ".teach.log");
  ASSERT_TRUE(daemon.Connected()) << teach.Output();
  ASSERT_TRUE(teach.WaitFor("recording", 20)) << teach.Output() << live.server->Output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  daemon.Motion(0, 175, 0, 0, 0, 0);  // up
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  daemon.Motion(0, 0, 0, 0, 0, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  teach.Signal(SIGINT);
  ASSERT_EQ(teach.Wait(30), 0) << teach.Output() << live.server->Output();
  EXPECT_NE(teach.Output().find("device spacemouse"), std::string::npos) << teach.Output();
  std::int64_t id = -1;
  auto store = StopAndOpenArchive(&live, "grace", &id);
  ASSERT_GE(id, 0);
  const auto runs = store->GetRuns(id).value();
  ASSERT_EQ(runs.size(), 2u) << teach.Output();
  EXPECT_EQ(runs[0].state, "E/F,7");
  EXPECT_EQ(runs[1].state, "N");
  const std::vector<storage::SampleRow> samples = store->GetSamples(id).value();
  const double z0 = samples.front().device[2], z1 = samples.back().device[2];
  std::printf("device lifted %.1f mm in %zu samples (24 mm expected)\n", 1e3 * (z1 - z0), samples.size());
  EXPECT_NEAR(z1 - z0, 0.024, 0.006);
  EXPECT_NEAR(samples.back().device[0], samples.front().device[0], 1e-9);
}
#endif

}  // namespace
}  // namespace virep
