// Faults over the wire against a real virep-server process on loopback: a client killed
// mid-demonstration, malformed and hostile messages, several sessions at once.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <fstream>
#include <cstdlib>
#include <optional>
#include <thread>

#include "common/io/file.h"
#include "common/io/scene_io.h"
#include "proto/dds/bus.h"
#include "proto/gen/Virep.h"
#include "proto/wire.h"
#include "storage/sqlite/sqlite_store.h"
#include "tests/e2e/process.h"
#include "tests/utilities/paper_demo.h"
#include "tests/utilities/run_cli.h"
#include "tests/utilities/temp_files.h"

namespace virep {
namespace {

using testing::Process;
using Clock = std::chrono::steady_clock;

int Domain(int offset) { return 100 + (::getpid() + 37 + offset) % 100; }

double Slack() { return testing::TimingSlack(); }

std::unique_ptr<Process> StartServer(const std::string& db, int domain, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv{VIREP_SERVER, "--db", db, "--domain", std::to_string(domain)};
  argv.insert(argv.end(), extra.begin(), extra.end());
  testing::AddSanitizerBudget(&argv);
  auto p = std::make_unique<Process>(argv, db + ".server.log");
  EXPECT_TRUE(p->WaitFor("virep-server ready", 20)) << p->Output();
  return p;
}

// For a test whose subject is not the silence bound: under a sanitizer a stall of either
// process on a loaded machine can outlast its 90 ms (KilledClient... measures that bound, with
// the slack), so such a server gets the slack on it.
std::vector<std::string> SilenceWithSlack() {
  if (Slack() == 1.0) return {};
  return {"--silence-timeout", std::to_string(0.09 * Slack())};
}

// A hand-written station on the bus, to send what virep-teach never would.
struct RawClient {
  std::unique_ptr<proto::Bus> bus;
  std::unique_ptr<proto::Writer<msg::SessionRequest>> req;
  std::unique_ptr<proto::Reader<msg::SessionReply>> rep;
  std::unique_ptr<proto::Writer<msg::HapticPose>> pose;
  std::uint64_t corr{0};
  std::optional<dlo::HapticDevice> device;  // Sent with every request when set, unvalidated.
  const std::string id = "raw-test-" + std::to_string(::getpid()) + "-" + std::to_string(Clock::now().time_since_epoch().count() % 1000000);
  explicit RawClient(int domain, const std::string& profile = "") {
    proto::BusOptions o;
    o.domain = domain;
    o.profile_file = profile;
    bus = proto::Bus::Create(o).value();
    req = bus->MakeWriter<msg::SessionRequest>(proto::Topic::kSessionRequest).value();
    rep = bus->MakeReader<msg::SessionReply>(proto::Topic::kSessionReply).value();
    pose = bus->MakeWriter<msg::HapticPose>(proto::Topic::kHapticPose).value();
    const auto deadline = Clock::now() + std::chrono::seconds(15);
    while (Clock::now() < deadline && (req->matched() == 0 || rep->counters().matched == 0 || pose->matched() == 0)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  msg::SessionReply Call(std::uint8_t kind, std::uint32_t session, const std::string& json = "") {
    return CallFrom(kind, session, 0, json);
  }
  msg::SessionReply CallFrom(std::uint8_t kind, std::uint32_t session, std::uint64_t from_seq, const std::string& json = "") {
    msg::SessionRequest r;
    r.from_seq(from_seq);
    r.client_id(id);
    r.correlation_id(++corr);
    r.kind(kind);
    r.session_id(session);
    r.scene_json(json);
    if (device) proto::DeviceToWire(*device, &r);
    req->Write(r);
    msg::SessionReply reply;
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < deadline) {
      while (rep->Take(&reply)) {
        if (reply.client_id().to_string() == id && reply.correlation_id() == corr) return reply;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << "no reply to request " << corr;
    return reply;
  }
};

// The integer right after `prefix` in `text` (first occurrence), or -1.
long NumberAfter(const std::string& text, const std::string& prefix) {
  const size_t at = text.find(prefix);
  if (at == std::string::npos) return -1;
  size_t i = at + prefix.size(), j = i;
  while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
  return j > i ? std::stol(text.substr(i, j - i)) : -1;
}

// The integer right before `suffix` in `text`, or -1.
long NumberBefore(const std::string& text, const std::string& suffix) {
  const size_t at = text.find(suffix);
  if (at == std::string::npos) return -1;
  size_t i = at;
  while (i > 0 && std::isdigit(static_cast<unsigned char>(text[i - 1]))) --i;
  return i < at ? std::stol(text.substr(i, at - i)) : -1;
}

// The line of `text` that contains `part`, or "".
std::string LineWith(const std::string& text, const std::string& part) {
  const size_t at = text.find(part);
  if (at == std::string::npos) return "";
  const size_t begin = text.rfind('\n', at) == std::string::npos ? 0 : text.rfind('\n', at) + 1;
  return text.substr(begin, text.find('\n', at) - begin);
}

// Malformed input is rejected and counted, and the session goes on to a complete demonstration.
GTEST_TEST(FaultsTest, MalformedMessagesAreRejectedCountedAndTheSessionContinues) {
  const std::string db = testing::FreshTempDb("faults-malformed");
  const int domain = Domain(0);
  auto server = StartServer(db, domain, SilenceWithSlack());
  RawClient c(domain);
  // Bad requests get clear error replies.
  EXPECT_FALSE(c.Call(9, 0).ok());
  msg::SessionReply bad_scene = c.Call(msg::kOpen, 0, "{\"format\": \"virep-scene/1\", \"objects\": 3}");
  EXPECT_FALSE(bad_scene.ok());
  EXPECT_NE(bad_scene.error().to_string().find("objects"), std::string::npos) << bad_scene.error().to_string();
  EXPECT_FALSE(c.Call(msg::kOpen, 0, std::string(proto::kMaxSceneJson + 1, ' ')).ok());
  EXPECT_FALSE(c.Call(msg::kStart, 777).ok());  // unknown session
  const std::string scene = io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4.json"), 1 << 26).value();
  // A device model that is none (a NaN, N/mm taken for N/m) is refused naming its field.
  c.device = dlo::HapticDevice{};
  c.device->max_force = NAN;
  msg::SessionReply bad_device = c.Call(msg::kOpen, 0, scene);
  EXPECT_FALSE(bad_device.ok());
  EXPECT_NE(bad_device.error().to_string().find("request.device.max_force is nan"), std::string::npos)
      << bad_device.error().to_string();
  c.device = dlo::HapticDevice{};
  c.device->max_stiffness = 2.0e6;
  EXPECT_NE(c.Call(msg::kOpen, 0, scene).error().to_string().find("request.device.max_stiffness"), std::string::npos);
  c.device.reset();
  msg::SessionReply open = c.Call(msg::kOpen, 0, scene);
  ASSERT_TRUE(open.ok()) << open.error().to_string();
  const std::uint32_t id = open.session_id();
  const geometry::Pose home = io::ParseScene(scene, "s").value().scene.dlo().initial_gripper;
  std::uint64_t seq = 0;
  auto send = [&](std::uint32_t session, std::uint64_t s, geometry::Pose X, double q_scale = 1.0) {
    msg::HapticPose m = proto::PoseToWire(session, s, 0, X, true);
    auto q = m.orientation();
    for (double& v : q) v *= q_scale;
    m.orientation(q);
    c.pose->Write(m);
  };
  for (int i = 0; i < 100; ++i) send(id, ++seq, home);
  ASSERT_TRUE(c.Call(msg::kStart, id).ok());
  long nan_sent = 0, skew_sent = 0, unknown_sent = 0, old_sent = 0;
  geometry::Pose nan = home;
  nan.translation().y() = NAN;
  geometry::Pose far = home;
  far.translation().x() = 1e308;
  auto next = Clock::now();
  for (int ms = 0; ms < 1500; ++ms) {
    next += std::chrono::milliseconds(1);
    send(id, ++seq, home);
    if (ms % 10 == 1) send(id, ++seq, nan), ++nan_sent;
    if (ms % 10 == 2) send(id, ++seq, home, 1.1), ++skew_sent;
    if (ms % 10 == 3) send(id, ++seq, far), ++nan_sent;
    if (ms % 10 == 4) send(id + 1000, ++seq, home), ++unknown_sent;
    if (ms % 10 == 5) send(id, seq - 5, home), ++old_sent;
    if (ms >= 600 && ms < 900) {
      for (int k = 0; k < 9; ++k) send(id, ++seq, home);  // A flood at 10x the rate.
    }
    std::this_thread::sleep_until(next);
  }
  msg::SessionReply stop = c.Call(msg::kStop, id);
  ASSERT_TRUE(stop.ok()) << stop.error().to_string() << server->Output();
  EXPECT_GT(stop.program_id(), 0);
  server->Signal(SIGTERM);
  ASSERT_EQ(server->Wait(20), 0);
  const std::string log = server->Output();
  // Best effort on loopback may lose a few; most must have been seen and counted.
  EXPECT_GE(NumberAfter(log, "poses rejected "), (nan_sent + skew_sent) * 9 / 10) << log;
  EXPECT_GE(NumberAfter(log, "out of order "), old_sent * 9 / 10) << log;
  EXPECT_GE(NumberBefore(log, " poses for unknown sessions"), unknown_sent * 9 / 10) << log;
  auto store = storage::OpenSqliteStore(db).value();
  const auto info = store->GetDemonstration(stop.demonstration_id()).value();
  EXPECT_EQ(info.status, storage::DemoStatus::kComplete);
  EXPECT_NEAR(static_cast<double>(info.num_samples), 1500, 300);
}

// A station resets its device and asks to start from the first pose read after the reset
// (from_seq): the server waits for that pose, so a pose still in flight from before cannot start
// the demonstration elsewhere (it did: the gate then held the gripper there for good). A pose
// that never comes gets a clear error, and the session still starts afterwards.
GTEST_TEST(FaultsTest, StartBeginsAtThePoseTheStationAskedFor) {
  const std::string db = testing::FreshTempDb("faults-from-seq");
  const int domain = Domain(6);
  auto server = StartServer(db, domain);
  RawClient c(domain);
  const std::string scene = io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4.json"), 1 << 26).value();
  msg::SessionReply open = c.Call(msg::kOpen, 0, scene);
  ASSERT_TRUE(open.ok()) << open.error().to_string();
  const std::uint32_t id = open.session_id();
  const geometry::Pose home = io::ParseScene(scene, "s").value().scene.dlo().initial_gripper;
  geometry::Pose up = home;
  up.translation().z() += 0.03;
  std::atomic<std::uint64_t> seq{0};
  for (int i = 0; i < 50; ++i) c.pose->Write(proto::PoseToWire(id, ++seq, 0, up, true));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  // Nothing comes from 10^9 on: refused, named, within about a second.
  const auto t0 = Clock::now();
  msg::SessionReply never = c.CallFrom(msg::kStart, id, 1'000'000'000ull);
  EXPECT_FALSE(never.ok());
  EXPECT_NE(never.error().to_string().find("no pose 1000000000"), std::string::npos) << never.error().to_string();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0 * Slack());
  // The reset: from the next seq on the device is home, sent only 100 ms after the request.
  const std::uint64_t from = seq.load() + 1;
  std::atomic<bool> done{false};
  std::thread station([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    auto next = Clock::now();
    while (!done.load()) {
      c.pose->Write(proto::PoseToWire(id, ++seq, 0, home, true));
      next += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(next);
    }
  });
  msg::SessionReply start = c.CallFrom(msg::kStart, id, from);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  msg::SessionReply stop = c.Call(msg::kStop, id);
  done = true;
  station.join();
  ASSERT_TRUE(start.ok()) << start.error().to_string();
  ASSERT_TRUE(stop.ok()) << stop.error().to_string();
  auto store = storage::OpenSqliteStore(db).value();
  const auto samples = store->GetSamples(stop.demonstration_id()).value();
  ASSERT_FALSE(samples.empty());
  EXPECT_NEAR(samples.front().device[2], home.translation().z(), 1e-9) << "the first sample is the pose from before the reset";
  for (const auto& row : samples) ASSERT_NEAR(row.device[2], home.translation().z(), 1e-9);
  server->Signal(SIGTERM);
  EXPECT_EQ(server->Wait(20), 0);
}

// A client killed mid-demonstration: the server notices within 100 ms of its last pose, marks
// the demonstration interrupted and keeps its samples; a second session is not disturbed.
GTEST_TEST(FaultsTest, KilledClientInterruptsItsDemonstrationOnlyAndKeepsItsSamples) {
  const std::string db = testing::FreshTempDb("faults-kill");
  const int domain = Domain(1);
  auto server = StartServer(db, domain);
  const std::string csv = testing::SourcePath("deploy/demos/paper-fig4.csv");
  const std::string d = std::to_string(domain);
  Process survivor({VIREP_TEACH, "--no-view", "--device", "replay:" + csv, "--scene", testing::SourcePath("deploy/scenes/paper-fig4-elastic.json"),
                    "--domain", d, "--quiet"},
                   db + ".survivor.log");
  Process victim({VIREP_TEACH, "--no-view", "--device", "replay:" + csv, "--scene", testing::SourcePath("deploy/scenes/paper-fig4.json"),
                  "--domain", d, "--quiet"},
                 db + ".victim.log");
  ASSERT_TRUE(victim.WaitFor("recording", 30)) << victim.Output();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  victim.Signal(SIGKILL);
  ASSERT_TRUE(server->WaitFor("went silent", 5)) << server->Output();
  const double detected = static_cast<double>(NumberAfter(server->Output(), "went silent ("));
  EXPECT_GE(detected, 0);
  EXPECT_LE(detected, 100 * Slack()) << server->Output();
  ASSERT_EQ(survivor.Wait(90), 0) << survivor.Output() << server->Output();
  EXPECT_NE(survivor.Output().find("stored"), std::string::npos);
  server->Signal(SIGTERM);
  ASSERT_EQ(server->Wait(20), 0);
  // Every pose time is a sample unless the server fell behind real time (an overloaded run,
  // e.g. under a sanitizer), which it must say: in its log and, beyond 1 %, to the station.
  const std::string line = LineWith(server->Output(), " complete with ");
  const long behind_ms = NumberBefore(line, " ms behind real time");
  ASSERT_GE(behind_ms, 0) << server->Output();
  const bool warned = survivor.Output().find("ms behind real time") != std::string::npos;
  auto store = storage::OpenSqliteStore(db).value();
  int complete = 0, interrupted = 0;
  const std::vector<storage::DemoInfo> demos = store->ListDemonstrations({}).value();
  for (const auto& info : demos) {
    if (info.status == storage::DemoStatus::kComplete) {
      ++complete;
      EXPECT_GT(info.num_samples + behind_ms, 14000) << line;
      const long threshold = 5 + info.num_samples / 100;  // The server's, rounded as its log is.
      if (behind_ms > threshold + 1) {
        EXPECT_TRUE(warned) << line << survivor.Output();
      } else if (behind_ms < threshold - 1) {
        EXPECT_FALSE(warned) << line << survivor.Output();
      }
    } else if (info.status == storage::DemoStatus::kInterrupted) {
      ++interrupted;
      EXPECT_GT(info.num_samples, 1500);  // About 2 s recorded before the kill.
      EXPECT_LT(info.num_samples, 6000);
    }
  }
  EXPECT_EQ(complete, 1);
  EXPECT_EQ(interrupted, 1);
}

// The server killed mid-demonstration: the station's commanded force is zero within 100 ms of
// the last force it received (its watchdog), and it gives up with a clear error.
GTEST_TEST(FaultsTest, KilledServerCutsTheStationsForceWithin100ms) {
  const std::string db = testing::FreshTempDb("faults-server-kill");
  const int domain = Domain(3);
  auto server = StartServer(db, domain);
  Process teach({VIREP_TEACH, "--no-view", "--device", "replay:" + testing::SourcePath("deploy/demos/paper-fig4.csv"), "--scene",
                 testing::SourcePath("deploy/scenes/paper-fig4.json"), "--domain", std::to_string(domain), "--quiet"},
                db + ".teach.log");
  ASSERT_TRUE(teach.WaitFor("recording", 30)) << teach.Output();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  server->Signal(SIGKILL);
  EXPECT_EQ(teach.Wait(30), 1) << teach.Output();
  const std::string out = teach.Output();
  const long ms = NumberAfter(out, "force zero ");
  EXPECT_GE(ms, 0) << out;
  // The fade reaches zero at 100 ms of age by construction (ForceSafetyTest); the station reports
  // it at its next tick, which a sanitizer build on two loaded cores may run late.
  EXPECT_LE(ms, 120 * Slack()) << out;
  EXPECT_NE(out.find("lost the server"), std::string::npos) << out;
}

using Cli = testing::CommandOutput;
Cli RunCli(const std::string& args) { return testing::RunCommand(std::string(VIREP_CLI) + " " + args); }

// `virep archive|program ... --server DOMAIN` gives the same output and exit code as against
// the file; what would touch the server's files on a client's behalf is refused.
GTEST_TEST(RemoteArchiveTest, CommandsThroughTheServerPrintWhatTheFileGives) {
  const std::string db = testing::FreshTempDb("remote-archive");
  const std::string scene = testing::SourcePath("deploy/scenes/paper-fig4.json");
  ASSERT_EQ(RunCli("archive import " + testing::SourcePath("deploy/demos/paper-fig4.csv") + " --scene " + scene +
                   " --operator ada --db " + db)
                .code,
            0);
  const int domain = Domain(4);
  auto server = StartServer(db, domain);
  const std::string remote = " --server " + std::to_string(domain);
  for (const char* cmd : {"archive list", "archive list --json", "archive show 1", "archive show 1 --json",
                                "program list", "program show 1", "archive export 1", "archive show 99",
                                "program show 42"}) {
    const Cli local = RunCli(std::string(cmd) + " --db " + db), far = RunCli(cmd + remote);
    EXPECT_EQ(far.code, local.code) << cmd << ": " << far.out.substr(0, 300);
    EXPECT_TRUE(far.out == local.out) << cmd << "\nlocal: " << local.out.substr(0, 300) << "\nremote: " << far.out.substr(0, 300);
  }
  const Cli status = RunCli("program status 1 validated" + remote);
  EXPECT_EQ(status.code, 0) << status.out;
  EXPECT_NE(RunCli("program show 1 --db " + db).out.find("validated"), std::string::npos);
  for (const std::string& cmd : std::vector<std::string>{"archive import x.csv --scene " + scene,
                                                         "archive export 1 --out /tmp/x.csv", "archive list --db /etc/passwd"}) {
    const Cli refused = RunCli(cmd + remote);
    EXPECT_EQ(refused.code, 2) << cmd << ": " << refused.out;
  }
  server->Signal(SIGTERM);
  EXPECT_EQ(server->Wait(20), 0);
  const Cli none = RunCli("archive list" + remote);
  EXPECT_EQ(none.code, 1) << none.out;
  EXPECT_NE(none.out.find("no virep-server"), std::string::npos) << none.out;
}

// A slow link (50 ms delay, 10 ms jitter, 5 % loss injected into the station's force stream):
// the demonstration completes and the rendered force stays bounded by the clamp and passive.
// (The closed loop on a stiff contact, where passivity matters, is PassivityTest: a replay
// device does not react to force.)
GTEST_TEST(FaultsTest, SlowLinkKeepsTheRenderedForceBoundedAndPassive) {
  const std::string db = testing::FreshTempDb("faults-slow-link");
  const int domain = Domain(5);
  // The impairment is on the force stream only; poses go out every millisecond.
  auto server = StartServer(db, domain, SilenceWithSlack());
  Process teach({VIREP_TEACH, "--no-view", "--device", "replay:" + testing::SourcePath("deploy/demos/paper-fig4.csv"), "--scene",
                 testing::SourcePath("deploy/scenes/paper-fig4.json"), "--domain", std::to_string(domain), "--quiet",
                 "--inject-delay", "50", "--inject-jitter", "10", "--inject-loss", "0.05"},
                db + ".teach.log");
  ASSERT_EQ(teach.Wait(90), 0) << teach.Output();
  const std::string out = teach.Output();
  const size_t at = out.find("observed energy ");
  ASSERT_NE(at, std::string::npos) << out;
  EXPECT_GE(std::stod(out.substr(at + 16)), -1e-9) << out;
  const size_t f = out.find("largest commanded force ");
  ASSERT_NE(f, std::string::npos) << out;
  EXPECT_LE(std::stod(out.substr(f + 24)), 10.0 + 1e-9) << out;
  // Between the late updates the station rendered on its local model, anchored at the poses the
  // server used: in contact the replay moves on by millimetres in a 60 ms round trip, newtons at
  // 2 kN/m (measured 9.4-9.6 N; anchored at the device's position on delivery instead, 0.9 N).
  const size_t l = out.find("the local model added up to ");
  ASSERT_NE(l, std::string::npos) << out;
  EXPECT_GT(std::stod(out.substr(l + 28)), 3.0) << out;
  EXPECT_EQ(out.find("tripped"), std::string::npos) << out;  // 50 ms late, never 100 ms silent.
  server->Signal(SIGTERM);
  EXPECT_EQ(server->Wait(20), 0);
}

// A second server on the domain would answer every station too: it refuses to start, naming
// the domain, and the first one goes on serving. After a clean stop the domain is free at once;
// after a kill, once the dead server's participant lease has run out (3 s).
GTEST_TEST(FaultsTest, ASecondServerOnTheDomainRefusesToStart) {
  const std::string db = testing::FreshTempDb("faults-two-servers");
  const int domain = Domain(7);
  auto first = StartServer(db, domain);
  Process second({VIREP_SERVER, "--db", db + ".2", "--domain", std::to_string(domain)}, db + ".second.log");
  EXPECT_EQ(second.Wait(30), 1) << second.Output();
  EXPECT_NE(second.Output().find("another virep-server serves DDS domain " + std::to_string(domain)),
            std::string::npos)
      << second.Output();
  EXPECT_EQ(second.Output().find("virep-server ready"), std::string::npos) << second.Output();
  EXPECT_NE(first->Output().find("another virep-server appeared"), std::string::npos) << first->Output();
  RawClient c(domain);
  const std::string scene = io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4.json"), 1 << 26).value();
  EXPECT_TRUE(c.Call(msg::kOpen, 0, scene).ok());
  first->Signal(SIGTERM);
  ASSERT_EQ(first->Wait(20), 0) << first->Output();
  auto after_stop = StartServer(db + ".3", domain);
  after_stop->Signal(SIGKILL);
  after_stop->Wait(20);
  const auto killed = Clock::now();
  auto after_kill = StartServer(db + ".4", domain);
  const double waited = std::chrono::duration<double>(Clock::now() - killed).count();
  std::printf("a server after a killed one was ready after %.2f s\n", waited);
  EXPECT_NE(after_kill->Output().find("virep-server ready"), std::string::npos) << after_kill->Output();
}

// The shipped loopback profile file loads and connects like the built-in one; a file that is
// not a profile is refused at start with a clear error and exit code 2.
GTEST_TEST(FaultsTest, ProfileFilesLoadOrAreRefused) {
  const std::string db = testing::FreshTempDb("faults-profile");
  const int domain = Domain(2);
  const std::string profile = testing::SourcePath("deploy/dds/loopback.xml");
  Process server({VIREP_SERVER, "--db", db, "--domain", std::to_string(domain), "--dds-profile", profile},
                 db + ".server.log");
  ASSERT_TRUE(server.WaitFor("virep-server ready", 20)) << server.Output();
  RawClient c(domain, profile);
  const std::string scene = io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4.json"), 1 << 26).value();
  EXPECT_TRUE(c.Call(msg::kOpen, 0, scene).ok());
  server.Signal(SIGINT);
  EXPECT_EQ(server.Wait(20), 0) << server.Output();
  Process bad({VIREP_SERVER, "--db", db, "--domain", std::to_string(domain), "--dds-profile",
               testing::SourcePath("deploy/scenes/paper-fig4.json")},
              db + ".bad.log");
  EXPECT_EQ(bad.Wait(20), 2) << bad.Output();
  EXPECT_NE(bad.Output().find("not a loadable Fast DDS XML profile"), std::string::npos) << bad.Output();
  // The shipped configuration file starts a server; an unknown key in one is refused.
  Process conf({VIREP_SERVER, "--config", testing::SourcePath("deploy/server.toml"), "--db", db, "--domain",
                std::to_string(domain)},
               db + ".conf.log");
  EXPECT_TRUE(conf.WaitFor("virep-server ready", 20)) << conf.Output();
  conf.Signal(SIGTERM);
  EXPECT_EQ(conf.Wait(20), 0);
  const std::string typo = db + ".typo.toml";
  std::ofstream(typo) << "db = \"" << db << "\"\nsilence-timout = 0.1\n";
  Process bad_conf({VIREP_SERVER, "--config", typo}, db + ".typo.log");
  EXPECT_EQ(bad_conf.Wait(20), 2) << bad_conf.Output();
}

// The number right after `prefix` in `text` (first occurrence), or -1.
double DecimalAfter(const std::string& text, const std::string& prefix) {
  const size_t at = text.find(prefix);
  return at == std::string::npos ? -1.0 : std::atof(text.c_str() + at + prefix.size());
}

// What a server whose budget no session fits answers when a session on `scene` opens: its
// refusal names the session's estimate on this machine.
std::string RefusalOfAServerWithoutBudget(const std::string& db, int domain, const std::string& scene) {
  auto server = StartServer(db, domain, {"--cpu-budget", "0.000001"});
  RawClient c(domain);
  const msg::SessionReply none = c.Call(msg::kOpen, 0, scene);
  EXPECT_FALSE(none.ok());
  server->Signal(SIGTERM);
  EXPECT_EQ(server->Wait(20), 0) << server->Output();
  return none.error().to_string();
}

// A session is admitted while the estimated CPU of all sessions, its own included, fits the
// server's --cpu-budget; the next is refused with the figures, the admitted ones go on, and a
// closed session's share is free again. The rule is checked on the figures the server names
// (estimates of the same scene differ by up to 30 % between opens on a loaded VM); the budget,
// three and a half times an estimate a first server named, admits at least two.
GTEST_TEST(FaultsTest, TheServerAdmitsSessionsWhileTheirCpuFitsItsBudget) {
  const std::string db = testing::FreshTempDb("faults-budget");
  const int domain = Domain(8);
  const std::string scene = io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json"), 1 << 26).value();
  const std::string first = RefusalOfAServerWithoutBudget(db, domain, scene);
  EXPECT_NE(first.find("the server's CPU budget is taken"), std::string::npos) << first;
  EXPECT_NE(first.find("the 0 open sessions hold 0.000 of the 0.000 cores of --cpu-budget"), std::string::npos) << first;
  const double cost = DecimalAfter(first, "needs about ");
  ASSERT_GT(cost, 0.0);
  const double budget = 3.5 * cost;
  char arg[32];
  std::snprintf(arg, sizeof arg, "%.6f", budget);
  auto server = StartServer(db + ".2", domain, {"--cpu-budget", arg});
  RawClient c(domain);
  std::vector<std::uint32_t> admitted;
  msg::SessionReply refused;
  for (int i = 0; i < 12; ++i) {
    const msg::SessionReply r = c.Call(msg::kOpen, 0, scene);
    if (!r.ok()) {
      refused = r;
      break;
    }
    admitted.push_back(r.session_id());
  }
  ASSERT_GE(admitted.size(), 2u) << refused.error() << server->Output();
  const std::string why = refused.error().to_string();
  ASSERT_NE(why.find("the " + std::to_string(admitted.size()) + " open sessions hold"), std::string::npos) << why;
  // The refused one would have taken the sessions past the budget; every admitted one fitted.
  const double taken = DecimalAfter(why, "open sessions hold "), needs = DecimalAfter(why, "needs about ");
  EXPECT_GT(taken + needs, budget - 0.002) << why;  // (figures printed to 3 decimals)
  EXPECT_LE(taken, budget) << why;
  for (std::uint32_t id : admitted) {
    const std::string line = LineWith(server->Output(), "session " + std::to_string(id) + " opened");
    EXPECT_GT(DecimalAfter(line, "(about "), 0.0) << line;
    EXPECT_LE(DecimalAfter(line, "; sessions "), budget + 0.001) << line;
  }
  // The admitted sessions still answer; closing all but one frees their shares.
  EXPECT_TRUE(c.Call(msg::kStart, admitted[0]).ok());
  EXPECT_TRUE(c.Call(msg::kAbort, admitted[0]).ok());
  for (size_t i = 1; i < admitted.size(); ++i) EXPECT_TRUE(c.Call(msg::kClose, admitted[i]).ok());
  const msg::SessionReply again = c.Call(msg::kOpen, 0, scene);
  EXPECT_TRUE(again.ok()) << again.error();
  server->Signal(SIGTERM);
  EXPECT_EQ(server->Wait(20), 0) << server->Output();
}

// Sessions that take more than their estimates hold what they take: a rigid-proxy session's
// step is a few microseconds, but streaming at 1 kHz costs the server's DDS threads more than
// that (and here the session polls for its poses, --spin-sessions -1, while the server has a
// spare core), so with a budget of two estimates the running session is measured above it:
// the server says so, and refuses the next session naming the measurement.
GTEST_TEST(FaultsTest, SessionsCostlierThanTheirEstimatesAreSaidAndHoldTheBudget) {
  const std::string db = testing::FreshTempDb("faults-budget-measured");
  const int domain = Domain(9);
  const std::string scene = io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4.json"), 1 << 26).value();
  const double cost = DecimalAfter(RefusalOfAServerWithoutBudget(db, domain, scene), "needs about ");
  ASSERT_GT(cost, 0.0);
  char budget[32];
  std::snprintf(budget, sizeof budget, "%.6f", 2.0 * cost);
  auto server = StartServer(db + ".2", domain, {"--cpu-budget", budget, "--spin-sessions", "-1"});
  RawClient c(domain);
  const msg::SessionReply open = c.Call(msg::kOpen, 0, scene);
  ASSERT_TRUE(open.ok()) << open.error() << server->Output();
  const geometry::Pose home = io::ParseScene(scene, "s").value().scene.dlo().initial_gripper;
  std::uint64_t seq = 0;
  for (int i = 0; i < 100; ++i) c.pose->Write(proto::PoseToWire(open.session_id(), ++seq, 0, home, true));
  ASSERT_TRUE(c.Call(msg::kStart, open.session_id()).ok());
  std::atomic<bool> streaming{true};
  std::thread station([&] {
    auto next = Clock::now();
    while (streaming.load()) {
      next += std::chrono::milliseconds(1);
      c.pose->Write(proto::PoseToWire(open.session_id(), ++seq, 0, home, true));
      std::this_thread::sleep_until(next);
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // two measurements
  const msg::SessionReply next = c.Call(msg::kOpen, 0, scene);
  streaming = false;
  station.join();
  EXPECT_FALSE(next.ok());
  const std::string why = next.error().to_string();
  const double estimated = DecimalAfter(why, "(estimated ");
  const double measured = DecimalAfter(why, ", measured ");
  EXPECT_LT(estimated, measured) << why;
  EXPECT_NEAR(DecimalAfter(why, "open sessions hold "), measured, 0.001) << why;
  EXPECT_TRUE(c.Call(msg::kAbort, open.session_id()).ok());
  // A last measurement above 1.1 budgets was logged when it crossed. In an optimised build the
  // DDS threads and the polling take several estimates (a sanitizer build's step is ten times
  // slower, its DDS threads less so: there the session may be measured below 1.1 budgets).
  if (testing::TimingSlack() == 1.0) {
    EXPECT_GT(measured, 1.1 * 2.0 * cost) << why;
  }
  if (measured > 1.1 * 2.0 * cost + 0.001) {
    EXPECT_NE(server->Output().find("more than --cpu-budget"), std::string::npos) << server->Output();
  }
  server->Signal(SIGTERM);
  EXPECT_EQ(server->Wait(20), 0) << server->Output();
}

// A budget that is not a number of cores is refused at start (exit 2), not taken as the default.
GTEST_TEST(FaultsTest, TheServerRefusesABudgetThatIsNotCores) {
  const std::string db = testing::FreshTempDb("faults-budget-bad");
  for (const char* bad : {"-0.5", "nan", "2000"}) {
    Process server({VIREP_SERVER, "--db", db, "--domain", std::to_string(Domain(8)), "--cpu-budget", bad},
                   db + ".bad.log");
    EXPECT_EQ(server.Wait(20), 2) << bad << ": " << server.Output();
    EXPECT_NE(server.Output().find("--cpu-budget"), std::string::npos) << server.Output();
  }
}

}  // namespace
}  // namespace virep
