// virep-bench-net: pose -> force round trip at 1 kHz over loopback DDS, a virep-server session
// (in this process, its own participant) against a raw Fast DDS echo of the same messages and
// QoS as the baseline, in the same run: the session's loop polling for its poses (the default
// while the server has a spare core per session) and sleeping on them. Prints p50 / p99 / max
// over the samples, then the capacity runs.
//
//   build/tests/bench/virep-bench-net [--samples N] [--domain D] [--sessions 1 4 8 16]
#include <sys/resource.h>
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

// The station side: streams poses at 1 kHz on session `session`, collects the round trip of
// each pose sequence number the first time a force echoes it (us).
Figures Stream(proto::Bus& bus, std::uint32_t session, int samples, const geometry::Pose& X) {
  auto pose = bus.MakeWriter<msg::HapticPose>(proto::Topic::kHapticPose).value();
  auto force = bus.MakeReader<msg::ForceFeedback>(proto::Topic::kForceFeedback).value();
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < deadline && (pose->matched() == 0 || force->counters().matched == 0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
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
  std::printf("%-34s p50 %7.1f us  p99 %7.1f us  max %8.1f us  (%zu of %zu poses echoed)\n", name, f.p50, f.p99,
              f.max, f.n, f.sent);
}

// Capacity: N sessions on the elastic paper scene with a 50-segment cable, all streamed from one
// thread at 1 kHz; per session the gaps between its force messages, late by more than 1 ms
// (p99 of the lateness), and the process CPU per session. `demo` null: every station holds the
// scene's initial gripper pose (the cable rests on the block, grasped: 51 contacts, the
// heaviest state of the paper's demonstration); else station i plays the demonstration forth
// and back from sample i L / N on (the sessions in different phases of the teaching).
struct Capacity {
  double late_p99_ms{0};
  double late_share{0};
  double cpu_per_session{0};  // cores
  int interrupted{0};         // sessions the server interrupted (their station seemed silent)
};

Capacity RunSessions(int n, int domain, const std::string& scene_json, double seconds, const teach::Demonstration* demo) {
  server::ServerOptions so;
  so.db = "/tmp/virep-bench-cap-" + std::to_string(::getpid()) + ".db";
  so.bus.domain = domain;
  so.max_sessions = 64;
  BenchServer bench(so, "stations");
  auto pose = bench.station().MakeWriter<msg::HapticPose>(proto::Topic::kHapticPose).value();
  auto force = bench.station().MakeReader<msg::ForceFeedback>(proto::Topic::kForceFeedback).value();
  bench.WaitMatched([&] { return pose->matched() > 0; });
  auto call = [&](std::uint8_t kind, std::uint32_t session, const std::string& json) {
    return bench.Call(kind, session, json);
  };

  std::vector<std::uint32_t> ids;
  for (int i = 0; i < n; ++i) ids.push_back(call(msg::kOpen, 0, scene_json).session_id());
  const geometry::Pose home = io::ParseScene(scene_json, "s").value().scene.dlo().initial_gripper;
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
  // The stations stream from their own thread all along, as real ones do while their
  // requests are pending (streaming from the requesting thread starved the first sessions of
  // poses while the later ones started: they were interrupted as silent).
  std::atomic<bool> streaming{true};
  std::thread streamer([&] {
    std::uint64_t seq = 0;
    auto next = Clock::now();
    const long L = demo ? static_cast<long>(demo->samples.size()) : 1;
    const long period = std::max(1L, 2 * (L - 1));
    while (streaming.load()) {
      next += std::chrono::milliseconds(1);
      ++seq;
      for (size_t i = 0; i < ids.size(); ++i) {
        const long m = (static_cast<long>(seq) + static_cast<long>(i) * L / n) % period;
        const teach::DemoSample* at = demo ? &demo->samples[m < L ? m : period - m] : nullptr;
        pose->Write(proto::PoseToWire(ids[i], seq, NowNs(), at ? at->X_WD : home, at ? at->grip : true));
      }
      std::this_thread::sleep_until(next);
    }
  });
  auto sleep_s = [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
  sleep_s(0.2);
  for (std::uint32_t id : ids) call(msg::kStart, id, "");
  sleep_s(0.2);  // every loop recording
  rusage r0{};
  ::getrusage(RUSAGE_SELF, &r0);
  const auto t0 = Clock::now();
  {
    std::lock_guard<std::mutex> lock(mu);
    measuring = true;
  }
  sleep_s(seconds);
  {
    std::lock_guard<std::mutex> lock(mu);
    measuring = false;
  }
  rusage r1{};
  ::getrusage(RUSAGE_SELF, &r1);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto cpu = [](const rusage& r) {
    return r.ru_utime.tv_sec + r.ru_stime.tv_sec + 1e-6 * (r.ru_utime.tv_usec + r.ru_stime.tv_usec);
  };
  force->OnData(nullptr);
  int interrupted = 0;  // An abort of a recording the server already ended: it interrupted it.
  for (std::uint32_t id : ids) interrupted += call(msg::kAbort, id, "").ok() ? 0 : 1;
  streaming = false;
  streamer.join();
  Capacity c;
  std::lock_guard<std::mutex> lock(mu);
  std::vector<double> all = late_ms;
  all.resize(std::max(gaps, late_ms.size()), 0.0);  // on-time gaps count as 0 lateness
  std::sort(all.begin(), all.end());
  if (!all.empty()) c.late_p99_ms = all[std::min(all.size() - 1, all.size() * 99 / 100)];
  c.late_share = gaps ? static_cast<double>(late_ms.size()) / gaps : 0.0;
  c.cpu_per_session = (cpu(r1) - cpu(r0)) / wall / n;
  c.interrupted = interrupted;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"virep-bench-net: pose -> force round trip over loopback DDS"};
  int samples = 5000, domain = 190 + ::getpid() % 20;  // The bench uses domain .. domain + 18.
  app.add_option("--samples", samples, "poses per case")->check(CLI::Range(100, 1000000));
  app.add_option("--domain", domain, "first DDS domain (the bench uses 19 from it)")->check(CLI::Range(0, 214));
  std::vector<int> session_counts = {1, 4, 8, 16};
  double capacity_seconds = 3.0;
  app.add_option("--sessions", session_counts, "session counts of the capacity run");
  app.add_option("--capacity-seconds", capacity_seconds, "seconds per capacity run")->check(CLI::Range(0.5, 60.0));
  CLI11_PARSE(app, argc, argv);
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
  // virep-server: the session's 1 kHz loop answers on its tick, polling for the pose (the
  // default for a server with a spare core) and sleeping on it.
  const Figures spin = ServerRoundTrip(domain + 1, scene_json, samples, home, -1);
  const Figures sleep = ServerRoundTrip(domain + 2, scene_json, samples, home, 0);
  std::printf("virep-bench-net: %d poses at 1 kHz per case, best effort, UDPv4 on 127.0.0.1\n", samples);
  Print("raw Fast DDS echo (baseline)", raw);
  const auto ratio = [&](const char* name, const Figures& f) {
    Print(name, f);
    std::printf("%-34s ratio to the echo: p50 %.2fx, p99 %.2fx\n", "", raw.p50 > 0 ? f.p50 / raw.p50 : 0.0,
                raw.p99 > 0 ? f.p99 / raw.p99 : 0.0);
  };
  ratio("virep-server, loop polls (default)", spin);
  ratio("virep-server, loop sleeps", sleep);

  // Capacity on the elastic paper scene with 50 segments (stations in this process too).
  auto scene = io::ParseScene(io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json"), 1 << 26).value(), "s").value();
  std::string fifty = scene.canonical_json;
  const std::string key = "\"segments\":";
  const size_t at = fifty.find(key);
  if (at != std::string::npos) fifty.replace(at + key.size(), fifty.find_first_of(",}", at) - at - key.size(), "50");
  const teach::Demonstration paper = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv")).value();
  for (const teach::Demonstration* demo : {static_cast<const teach::Demonstration*>(nullptr), &paper}) {
    std::printf("\ncapacity, elastic paper scene with 50 segments, %s, %.0f s each (late = force gap beyond 2 ms):\n",
                demo ? "stations replaying the paper demonstration in different phases"
                     : "grippers held at the start (the cable resting on the block)",
                capacity_seconds);
    for (int n : session_counts) {
      const Capacity c = RunSessions(n, domain + 3 + n % 16, fifty, capacity_seconds, demo);
      std::printf("  %2d sessions: lateness p99 %6.2f ms, late gaps %5.2f %%, process CPU %.3f cores per session", n,
                  c.late_p99_ms, 100.0 * c.late_share, c.cpu_per_session);
      // A result built on a failure says so: an interrupted session sent no more forces.
      if (c.interrupted > 0) std::printf("  -- INVALID: %d of %d sessions interrupted (overloaded)", c.interrupted, n);
      std::printf("\n");
    }
  }
  return 0;
}
