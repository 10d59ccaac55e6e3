// virep-bench-net: pose -> force round trip at 1 kHz over loopback DDS, a virep-server session
// (in this process, its own participant) against a raw Fast DDS echo of the same messages and
// QoS as the baseline, in the same run: the session's loop polling for its poses (the default
// while the server has a spare core per session) and sleeping on them. Prints p50 / p99 / max
// over the samples, then the capacity runs.
//
//   build/tests/bench/virep-bench-net [--samples N] [--domain D] [--sessions 1 4 8 16]
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/io/demo_csv.h"
#include "common/io/file.h"
#include "common/io/scene_io.h"
#include "proto/dds/bus.h"
#include "proto/gen/Virep.h"
#include "proto/wire.h"
#include "server/admission.h"
#include "server/scheduling.h"
#include "server/server.h"
#include "tests/utilities/paper_demo.h"

namespace {

using namespace virep;
using Clock = std::chrono::steady_clock;

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

struct Figures {
  double p50{0}, p99{0}, max{0};
  size_t n{0};
  size_t sent{0};
};

Figures Summarize(std::vector<double> v, size_t sent) {
  Figures f;
  f.sent = sent;
  f.n = v.size();
  if (v.empty()) return f;
  std::sort(v.begin(), v.end());
  f.p50 = v[v.size() / 2];
  f.p99 = v[std::min(v.size() - 1, v.size() * 99 / 100)];
  f.max = v.back();
  return f;
}

// Waits (10 s at most) until a station's pose writer and force reader are matched.
void WaitMatched(proto::Writer<msg::HapticPose>& pose, proto::Reader<msg::ForceFeedback>& force) {
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < deadline && (pose.matched() == 0 || force.counters().matched == 0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// The station side: streams poses at 1 kHz on session `session`, collects the round trip of
// each pose sequence number the first time a force echoes it (us).
Figures Stream(proto::Bus& bus, std::uint32_t session, int samples, const geometry::Pose& X) {
  auto pose = bus.MakeWriter<msg::HapticPose>(proto::Topic::kHapticPose).value();
  auto force = bus.MakeReader<msg::ForceFeedback>(proto::Topic::kForceFeedback).value();
  WaitMatched(*pose, *force);
  std::mutex mu;
  std::vector<double> rtt;
  rtt.reserve(samples);
  std::uint64_t last_echo = 0;
  force->OnData([&] {
    msg::ForceFeedback f;
    while (force->Take(&f)) {
      const std::int64_t now = NowNs();
      std::lock_guard<std::mutex> lock(mu);
      if (f.session_id() != session || f.seq_echo() <= last_echo || f.seq_echo() <= 200) continue;
      last_echo = f.seq_echo();
      rtt.push_back(static_cast<double>(now - f.pose_stamp_ns()) * 1e-3);
    }
  });
  auto next = Clock::now();
  for (int i = 1; i <= samples + 200; ++i) {  // 200 warm-up samples
    next += std::chrono::milliseconds(1);
    pose->Write(proto::PoseToWire(session, i, NowNs(), X, true));
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  force->OnData(nullptr);
  std::lock_guard<std::mutex> lock(mu);
  return Summarize(rtt, samples);
}

// A session request and its reply (10 s at most), as a station sends it.
msg::SessionReply Call(proto::Writer<msg::SessionRequest>& req, proto::Reader<msg::SessionReply>& rep,
                       std::uint8_t kind, std::uint32_t session, std::uint64_t corr, const std::string& json) {
  msg::SessionRequest r;
  r.client_id("bench");
  r.correlation_id(corr);
  r.kind(kind);
  r.session_id(session);
  r.scene_json(json);
  req.Write(r);
  msg::SessionReply reply;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < deadline) {
    while (rep.Take(&reply)) {
      if (reply.correlation_id() == corr) return reply;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return reply;
}

// A virep-server in this process on `domain`, serving until destroyed (then its archive file
// is removed), and a station participant's request/reply pair matched to it.
class BenchServer {
 public:
  BenchServer(server::ServerOptions so, const std::string& name) : db_(so.db) {
    srv_ = server::Server::Start(so).value();
    serve_ = std::thread([this] { srv_->Run(stop_); });
    proto::BusOptions o;
    o.domain = so.bus.domain;
    o.participant_name = name;
    station_ = proto::Bus::Create(o).value();
    req_ = station_->MakeWriter<msg::SessionRequest>(proto::Topic::kSessionRequest).value();
    rep_ = station_->MakeReader<msg::SessionReply>(proto::Topic::kSessionReply).value();
  }
  ~BenchServer() {
    stop_ = true;
    serve_.join();
    srv_.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) ::unlink((db_ + suffix).c_str());
  }
  proto::Bus& station() { return *station_; }
  server::Server& server() { return *srv_; }
  /// Waits (10 s at most) until the requests, and whatever else `ready` asks, are matched.
  void WaitMatched(const std::function<bool()>& ready) {
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (Clock::now() < deadline && (req_->matched() == 0 || rep_->counters().matched == 0 || !ready())) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  msg::SessionReply Call(std::uint8_t kind, std::uint32_t session, const std::string& json) {
    return ::Call(*req_, *rep_, kind, session, ++corr_, json);
  }

 private:
  std::string db_;
  std::unique_ptr<server::Server> srv_;
  std::atomic<bool> stop_{false};
  std::thread serve_;
  std::unique_ptr<proto::Bus> station_;
  std::unique_ptr<proto::Writer<msg::SessionRequest>> req_;
  std::unique_ptr<proto::Reader<msg::SessionReply>> rep_;
  std::uint64_t corr_{0};
};

// One session on the paper scene: the round trip of poses streamed at 1 kHz. `spin_sessions`
// as ServerOptions.
Figures ServerRoundTrip(int domain, const std::string& scene_json, int samples, const geometry::Pose& home,
                        int spin_sessions) {
  server::ServerOptions so;
  so.db = "/tmp/virep-bench-net-" + std::to_string(::getpid()) + ".db";
  so.bus.domain = domain;
  so.spin_sessions = spin_sessions;
  BenchServer bench(so, "station");
  bench.WaitMatched([] { return true; });
  const msg::SessionReply open = bench.Call(msg::kOpen, 0, scene_json);
  bench.Call(msg::kStart, open.session_id(), "");
  const Figures f = Stream(bench.station(), open.session_id(), samples, home);
  bench.Call(msg::kAbort, open.session_id(), "");
  return f;
}

void Print(const char* name, const Figures& f) {
  std::printf("%-36s p50 %7.1f us  p99 %7.1f us  max %8.1f us  (%zu of %zu poses echoed)\n", name, f.p50, f.p99,
              f.max, f.n, f.sent);
}

// Capacity: N sessions on the elastic paper scene with a 50-segment cable. The stations run in
// a child process (`--station-child`), as stations run on other machines: they stream every
// session's poses from one thread at 1 kHz and take the force messages; per session the gaps
// between its force messages, late by more than 1 ms (p99 of the lateness). The server's CPU
// (this process) and the stations' (the child) are measured apart over the same window.
// `replay` false: every station holds the scene's initial gripper pose (the cable rests on the
// block, grasped: 51 contacts, the heaviest state of the paper's demonstration); true: station
// i plays the paper demonstration forth and back from sample i L / N on (the sessions in
// different phases of the teaching).
struct Capacity {
  double tick_p50_ms{0};  // the server's tick lateness (tick_lateness.h), every session's ticks
  double tick_p99_ms{0};
  double late_p99_ms{0};  // the force gaps at the stations: lateness beyond 1 ms
  double late_share{0};
  double server_cpu_per_session{0};   // cores
  double station_cpu_per_session{0};  // cores
  int interrupted{0};                 // sessions the server interrupted (their station seemed silent)
  bool station_failed{false};
};


std::string FiftySegmentScene() {
  auto scene = io::ParseScene(io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json"), 1 << 26).value(), "s").value();
  std::string fifty = scene.canonical_json;
  const std::string key = "\"segments\":";
  const size_t at = fifty.find(key);
  if (at != std::string::npos) fifty.replace(at + key.size(), fifty.find_first_of(",}", at) - at - key.size(), "50");
  return fifty;
}

// The child: streams poses for `ids` until told to quit on stdin ('m' starts measuring, 'e'
// ends it and prints "late_p99_ms late_share cpu_cores", 'q' quits). @returns the exit code.
int StationChild(int domain, const std::vector<std::uint32_t>& ids, bool replay) {
  proto::BusOptions o;
  o.domain = domain;
  o.participant_name = "stations";
  auto bus = proto::Bus::Create(o).value();
  auto pose = bus->MakeWriter<msg::HapticPose>(proto::Topic::kHapticPose).value();
  auto force = bus->MakeReader<msg::ForceFeedback>(proto::Topic::kForceFeedback).value();
  WaitMatched(*pose, *force);
  const geometry::Pose home = io::ParseScene(FiftySegmentScene(), "s").value().scene.dlo().initial_gripper;
  const teach::Demonstration demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  std::mutex mu;
  std::map<std::uint32_t, std::int64_t> last;
  std::vector<double> late_ms;
  std::size_t gaps = 0;
  bool measuring = false;
  force->OnData([&] {
    msg::ForceFeedback f;
    while (force->Take(&f)) {
      const std::int64_t now = NowNs();
      std::lock_guard<std::mutex> lock(mu);
      auto it = last.find(f.session_id());
      if (it != last.end() && measuring) {
        const double gap = static_cast<double>(now - it->second) * 1e-6 - 1.0;
        ++gaps;
        if (gap > 1.0) late_ms.push_back(gap);
      }
      last[f.session_id()] = now;
    }
  });
  std::atomic<bool> streaming{true};
  std::thread streamer([&] {
    std::uint64_t seq = 0;
    auto next = Clock::now();
    const long L = replay ? static_cast<long>(demo.samples.size()) : 1;
    const long period = std::max(1L, 2 * (L - 1));
    const long n = static_cast<long>(ids.size());
    while (streaming.load()) {
      next += std::chrono::milliseconds(1);
      ++seq;
      for (size_t i = 0; i < ids.size(); ++i) {
        const long m = (static_cast<long>(seq) + static_cast<long>(i) * L / n) % period;
        const teach::DemoSample* at = replay ? &demo.samples[m < L ? m : period - m] : nullptr;
        pose->Write(proto::PoseToWire(ids[i], seq, NowNs(), at ? at->X_WD : home, at ? at->grip : true));
      }
      std::this_thread::sleep_until(next);
    }
  });
  std::printf("ready\n");
  std::fflush(stdout);
  double cpu0 = 0;
  Clock::time_point t0;
  for (int c; (c = std::getchar()) != EOF && c != 'q';) {
    std::lock_guard<std::mutex> lock(mu);
    if (c == 'm') {
      measuring = true;
      cpu0 = server::ProcessCpuSeconds();
      t0 = Clock::now();
    } else if (c == 'e') {
      measuring = false;
      const double cores = (server::ProcessCpuSeconds() - cpu0) / std::chrono::duration<double>(Clock::now() - t0).count();
      std::vector<double> all = late_ms;
      all.resize(std::max(gaps, late_ms.size()), 0.0);  // on-time gaps count as 0 lateness
      std::sort(all.begin(), all.end());
      const double p99 = all.empty() ? 0.0 : all[std::min(all.size() - 1, all.size() * 99 / 100)];
      std::printf("%.6f %.6f %.6f\n", p99, gaps ? static_cast<double>(late_ms.size()) / gaps : 0.0, cores);
      std::fflush(stdout);
    }
  }
  force->OnData(nullptr);
  streaming = false;
  streamer.join();
  return 0;
}

// The child process and the pipes to its stdin and stdout.
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
    posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    for (int fd : {in[0], in[1], out[0], out[1]}) posix_spawn_file_actions_addclose(&fa, fd);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, "/proc/self/exe", &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    ::close(in[0]);
    ::close(out[1]);
    to_ = ::fdopen(in[1], "w");
    from_ = ::fdopen(out[0], "r");
  }
  ~Child() {
    if (to_) std::fclose(to_);  // EOF: the child quits
    if (from_) std::fclose(from_);
    if (pid_ > 0) ::waitpid(pid_, nullptr, 0);
  }
  bool Send(char c) { return to_ && std::fputc(c, to_) != EOF && std::fflush(to_) == 0; }
  std::string ReadLine() {
    char line[256];
    return from_ && std::fgets(line, sizeof line, from_) ? std::string(line) : std::string();
  }

 private:
  pid_t pid_{-1};
  FILE* to_{nullptr};
  FILE* from_{nullptr};
};

// `tick_slice_us`: the server's --tick-slice (0: the kernel's default slice, the baseline);
// `tick_priority`: its --tick-priority (real-time loops need a budget: all the machine's cores).
Capacity RunSessions(int n, int domain, const std::string& scene_json, double seconds, bool replay, int tick_slice_us,
                     int tick_priority) {
  server::ServerOptions so;
  so.tick_slice_us = tick_slice_us;
  so.tick_priority = tick_priority;
  so.db = "/tmp/virep-bench-cap-" + std::to_string(::getpid()) + ".db";
  so.bus.domain = domain;
  so.max_sessions = 64;
  so.cpu_budget = tick_priority > 0 ? std::thread::hardware_concurrency() : 0.0;  // beyond the admission
  BenchServer bench(so, "requests");
  bench.WaitMatched([] { return true; });
  std::vector<std::uint32_t> ids;
  std::string list;
  for (int i = 0; i < n; ++i) {
    ids.push_back(bench.Call(msg::kOpen, 0, scene_json).session_id());
    list += (i ? "," : "") + std::to_string(ids.back());
  }
  Capacity c;
  // The stations stream from their start on, as real ones do while their requests are pending
  // (a station that is not streaming yet would be interrupted as silent).
  Child stations({"virep-bench-net", "--station-child", "--domain", std::to_string(domain), "--ids", list,
                  "--replay", replay ? "1" : "0"});
  if (stations.ReadLine() != "ready\n") {
    c.station_failed = true;
    return c;
  }
  auto sleep_s = [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
  sleep_s(0.2);
  for (std::uint32_t id : ids) bench.Call(msg::kStart, id, "");
  sleep_s(0.2);  // every loop recording
  const double cpu0 = server::ProcessCpuSeconds();
  const auto t0 = Clock::now();
  const server::LatenessCounts late0 = bench.server().TickLateness();
  stations.Send('m');
  sleep_s(seconds);
  stations.Send('e');
  const server::LatenessCounts late = bench.server().TickLateness() - late0;
  c.tick_p50_ms = late.QuantileMs(0.5);
  c.tick_p99_ms = late.QuantileMs(0.99);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double server_cores = (server::ProcessCpuSeconds() - cpu0) / wall;
  double station_cores = 0;
  c.station_failed = std::sscanf(stations.ReadLine().c_str(), "%lf %lf %lf", &c.late_p99_ms, &c.late_share, &station_cores) != 3;
  for (std::uint32_t id : ids) c.interrupted += bench.Call(msg::kAbort, id, "").ok() ? 0 : 1;
  c.server_cpu_per_session = server_cores / n;
  c.station_cpu_per_session = station_cores / n;
  return c;
}

// A neighbour on the server's machine: `threads` threads that spin until stdin closes (the
// capacity runs under `--neighbour-load`, a server that shares its cores with other work).
int NeighbourChild(int threads) {
  std::atomic<bool> stop{false};
  std::vector<std::thread> burners;
  for (int i = 0; i < threads; ++i) {
    burners.emplace_back([&] {
      volatile std::uint64_t x = 0;
      while (!stop.load(std::memory_order_relaxed)) x = x + 1;
    });
  }
  std::printf("ready\n");
  std::fflush(stdout);
  while (std::getchar() != EOF) {
  }
  stop = true;
  for (std::thread& t : burners) t.join();
  return 0;
}

// How many sessions on `scene_json` a server with the default --cpu-budget admits (it refuses
// the next one).
int AdmittedByDefault(int domain, const std::string& scene_json) {
  server::ServerOptions so;
  so.db = "/tmp/virep-bench-admit-" + std::to_string(::getpid()) + ".db";
  so.bus.domain = domain;
  so.max_sessions = 64;
  BenchServer bench(so, "requests");
  bench.WaitMatched([] { return true; });
  int admitted = 0;
  while (admitted < so.max_sessions && bench.Call(msg::kOpen, 0, scene_json).ok()) ++admitted;
  return admitted;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"virep-bench-net: pose -> force round trip over loopback DDS"};
  // The bench uses domain .. domain + kDomainSpan (the stations' process one of them); DDS
  // domain ids go up to 232.
  constexpr int kMaxDomain = 232, kDomainSpan = 19;
  int samples = 5000, domain = 190 + ::getpid() % 20;
  app.add_option("--samples", samples, "poses per case")->check(CLI::Range(100, 1000000));
  app.add_option("--domain", domain, "first DDS domain, at most 213 (the bench uses 20 from it)");  // checked below
  std::vector<int> session_counts = {1, 4, 8, 16};
  double capacity_seconds = 3.0;
  app.add_option("--sessions", session_counts, "session counts of the capacity run");
  app.add_option("--capacity-seconds", capacity_seconds, "seconds per capacity run")->check(CLI::Range(0.5, 60.0));
  int neighbour_load = 0;
  app.add_option("--neighbour-load", neighbour_load,
                 "threads of another process that spin on the machine during the capacity runs (a shared server)")
      ->check(CLI::Range(0, 64));
  // Internal: the capacity run's stations, in a process of their own.
  bool station_child = false, replay = false;
  std::vector<std::uint32_t> ids;
  app.add_flag("--station-child", station_child)->group("");
  app.add_option("--ids", ids)->delimiter(',')->group("");
  app.add_option("--replay", replay)->group("");
  int neighbour_child = 0;
  app.add_option("--neighbour-child", neighbour_child)->group("");
  CLI11_PARSE(app, argc, argv);
  if (neighbour_child > 0) return NeighbourChild(neighbour_child);
  const int max_domain = station_child ? kMaxDomain : kMaxDomain - kDomainSpan;
  if (domain < 0 || domain > max_domain) {
    std::fprintf(stderr, "--domain: %d is not a DDS domain the bench can use (0 .. %d)\n", domain, max_domain);
    return 2;
  }
  if (station_child) return StationChild(domain, ids, replay);
  const std::string scene_json = io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4.json"), 1 << 26).value();
  const geometry::Pose home = geometry::MakePose({0.6, 0.0, 0.105});

  // Baseline: a raw echo with the same messages and QoS, answering from the data callback.
  Figures raw;
  {
    proto::BusOptions o;
    o.domain = domain;
    o.participant_name = "echo";
    auto echo_bus = proto::Bus::Create(o).value();
    auto in = echo_bus->MakeReader<msg::HapticPose>(proto::Topic::kHapticPose).value();
    auto out = echo_bus->MakeWriter<msg::ForceFeedback>(proto::Topic::kForceFeedback).value();
    msg::ForceFeedback reply;
    in->OnData([&] {
      msg::HapticPose p;
      while (in->Take(&p)) {
        reply.session_id(p.session_id());
        reply.seq_echo(p.seq());
        reply.pose_stamp_ns(p.stamp_ns());
        out->Write(reply);
      }
    });
    o.participant_name = "station";
    auto station = proto::Bus::Create(o).value();
    raw = Stream(*station, 1, samples, home);
    in->OnData(nullptr);
  }
  // virep-server: the session's 1 kHz loop answers on its tick, sleeping on its pose (the
  // default) and polling for it (--spin-sessions -1: while the server has a spare core).
  const Figures spin = ServerRoundTrip(domain + 1, scene_json, samples, home, -1);
  const Figures sleep = ServerRoundTrip(domain + 2, scene_json, samples, home, 0);
  std::printf("virep-bench-net: %d poses at 1 kHz per case, best effort, UDPv4 on 127.0.0.1\n", samples);
  Print("raw Fast DDS echo (baseline)", raw);
  const auto ratio = [&](const char* name, const Figures& f) {
    Print(name, f);
    std::printf("%-36s ratio to the echo: p50 %.2fx, p99 %.2fx\n", "", raw.p50 > 0 ? f.p50 / raw.p50 : 0.0,
                raw.p99 > 0 ? f.p99 / raw.p99 : 0.0);
  };
  ratio("virep-server, loop sleeps (default)", sleep);
  ratio("virep-server, loop polls", spin);

  // Capacity on the elastic paper scene with 50 segments (the stations in a child process).
  const std::string fifty = FiftySegmentScene();
  std::printf("\nadmission: with the default --cpu-budget (%.1f of %u cores) the server admits %d sessions on the"
              " elastic paper scene with 50 segments (the capacity runs below go beyond it: --cpu-budget 0)\n",
              server::CpuBudget(-1.0, static_cast<int>(std::thread::hardware_concurrency())),
              std::thread::hardware_concurrency(), AdmittedByDefault(domain + kDomainSpan, fifty));
  std::unique_ptr<Child> neighbour;
  if (neighbour_load > 0) {
    neighbour = std::make_unique<Child>(std::vector<std::string>{"virep-bench-net", "--neighbour-child", std::to_string(neighbour_load)});
    if (neighbour->ReadLine() != "ready\n") {
      std::fprintf(stderr, "--neighbour-load: the neighbour's process did not start\n");
      return 1;
    }
    std::printf("\nneighbour load: another process spins %d thread(s) through the capacity runs below\n", neighbour_load);
  }
  const int tick_slice = server::ServerOptions{}.tick_slice_us;
  constexpr int kBenchPriority = 40;
  const Status realtime = server::CheckRealtimeAllowed(kBenchPriority);
  for (const bool replaying : {false, true}) {
    std::printf("\ncapacity, elastic paper scene with 50 segments, %s, %.0f s each (tick lateness: a tick's start after"
                " its pose came or its deadline, at the server, 25 us bins; force gaps: late beyond 2 ms between two"
                " force messages at the stations, in another process; loops on a %d us scheduler slice unless said):\n",
                replaying ? "stations replaying the paper demonstration in different phases"
                          : "grippers held at the start (the cable resting on the block)",
                capacity_seconds, tick_slice);
    const auto run = [&](int n, int slice_us, int priority, const char* label) {
      const Capacity c = RunSessions(n, domain + 3 + n % 16, fifty, capacity_seconds, replaying, slice_us, priority);
      if (c.station_failed) {
        std::printf("  %2d sessions%s: -- FAILED: the stations' process did not report\n", n, label);
        return;
      }
      std::printf("  %2d sessions%s: tick lateness p50 %5.3f p99 %5.3f ms; force gaps: lateness p99 %5.2f ms, late"
                  " %5.2f %%; CPU per session: server %.3f cores, stations %.3f", n, label, c.tick_p50_ms,
                  c.tick_p99_ms, c.late_p99_ms, 100.0 * c.late_share, c.server_cpu_per_session,
                  c.station_cpu_per_session);
      // A result built on a failure says so: an interrupted session sent no more forces.
      if (c.interrupted > 0) std::printf("  -- INVALID: %d of %d sessions interrupted (overloaded)", c.interrupted, n);
      std::printf("\n");
    };
    for (int n : session_counts) run(n, tick_slice, 0, "");
    // Side by side: the most sessions with the loops on the kernel's default slice (the
    // baseline) and real-time (--tick-priority, where this process may).
    if (!session_counts.empty()) {
      const int most = *std::max_element(session_counts.begin(), session_counts.end());
      run(most, 0, 0, ", kernel's default slice (baseline)");
      if (realtime.ok()) {
        run(most, tick_slice, kBenchPriority, ", real-time loops (--tick-priority 40)");
      } else {
        std::printf("  real-time loops not measured: %s\n", realtime.message().c_str());
      }
    }
  }
  return 0;
}
