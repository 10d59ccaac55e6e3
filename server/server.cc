#include "server/server.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include <spdlog/spdlog.h>

#include "client/cli/archive_cmd.h"
#include "common/io/analysis_text.h"
#include "server/admission.h"
#include "storage/archive.h"
#include "storage/sqlite/sqlite_store.h"

namespace virep::server {

namespace {

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The session's coupling for the log: what the operator will feel the cable through.
std::string CouplingText(const dlo::ElasticOptions& o, bool from_station) {
  std::string t = fmt::format("{:.0f} N/m, {:.3g} N s/m, {:.3g} N peak", o.coupling_stiffness, o.coupling_damping, o.max_force);
  t += o.coupling_rotation ? fmt::format(", rotation {:.3g} N m/rad", o.coupling_rot_stiffness) : ", rotation follows the device";
  return t + (from_station ? " (the station's device)" : " (a Phantom-class device: the station gave no model)");
}

msg::SessionReply ReplyTo(const msg::SessionRequest& req) {
  msg::SessionReply r;
  r.client_id(req.client_id());
  r.correlation_id(req.correlation_id());
  r.session_id(req.session_id());
  r.ok(true);
  r.demonstration_id(0);
  r.program_id(0);
  return r;
}

// An unsolicited reply to a station (correlation id 0): the server ended its demonstration.
msg::SessionReply NoteTo(const std::string& client, std::uint32_t session) {
  msg::SessionReply r;
  r.client_id(client);
  r.session_id(session);
  r.correlation_id(0);
  r.ok(true);
  r.demonstration_id(0);
  r.program_id(0);
  return r;
}

msg::SessionReply Error(msg::SessionReply r, const std::string& message) {
  r.ok(false);
  r.error(message.substr(0, 1000));
  return r;
}

// An overloaded server steps the fixed 1 ms slower than real time: the demonstration it
// stores is slowed down against the operator's motion, and the operator felt it late.
void AddOverloadWarning(const LiveSession& s, teach::AnalysisResult* analysis) {
  const double behind = s.behind_real_time_ms();
  if (behind <= 5.0 + 0.01 * static_cast<double>(analysis->samples)) return;
  char line[160];
  std::snprintf(line, sizeof line, "the server ran %.0f ms behind real time over %ld samples (overloaded): the "
                "recording is slower than the demonstration", behind, analysis->samples);
  analysis->warnings.emplace_back(line);
}

long MaxDemoSamples(const ServerOptions& o) { return std::lround(o.max_demo_seconds * 1000.0); }

constexpr char kServerName[] = "virep-server";

// Another server on the domain would answer every station's requests too: two session tables
// with the same ids, poses taken by both, forces from both in one hand. Waits one announcement
// period and a little (a peer's first announcement can be missed: measured, a server on this
// host was seen after 0.95 s), then, while one is known, for its lease to run out (a killed one
// is forgotten then), and refuses if one is still there. Capped for profiles with long periods.
Status CheckAloneOnDomain(const std::atomic<int>& other_servers, const proto::Bus& bus, int domain) {
  using Seconds = std::chrono::duration<double>;
  constexpr double kMargin = 0.3, kMaxWait = 10.0;  // s
  std::this_thread::sleep_for(Seconds(std::min(bus.announcement_period() + kMargin, kMaxWait)));
  const auto until = std::chrono::steady_clock::now() + Seconds(std::min(bus.lease() + kMargin, kMaxWait));
  while (other_servers.load() > 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (other_servers.load() == 0) return Status::Ok();
  return Status::Unavailable("another virep-server serves DDS domain " + std::to_string(domain) +
                             ": stations would be answered by both; stop it or start this one with another --domain");
}


// Real-time loops preempt every other thread: only within a CPU budget (the admission keeps them
// from taking the cores the DDS and request threads need) and only when the kernel grants it.
Status CheckTickPriority(const ServerOptions& options) {
  if (options.tick_priority == 0) return Status::Ok();
  if (options.tick_priority < kMinTickPriority || options.tick_priority > kMaxTickPriority) {
    return Status::InvalidArgument("--tick-priority must be in [" + std::to_string(kMinTickPriority) + ", " +
                                   std::to_string(kMaxTickPriority) + "] or 0 (normal threads)");
  }
  if (options.cpu_budget == 0.0) {
    return Status::InvalidArgument("--tick-priority needs a CPU budget: with --cpu-budget 0 real-time loops could take "
                                   "every core from the threads that bring their poses");
  }
  // A real-time thread's yield lets only real-time threads run: polling, it would keep the
  // thread that brings its pose off its core.
  if (options.spin_sessions != 0) {
    return Status::InvalidArgument("--tick-priority and --spin-sessions exclude each other: a real-time loop polling for "
                                   "its pose would keep the thread that brings it off its core");
  }
  Status allowed = CheckRealtimeAllowed(options.tick_priority);
  if (!allowed.ok()) return Status::Unavailable("--tick-priority " + std::to_string(options.tick_priority) + ": " + allowed.message());
  return Status::Ok();
}
}  // namespace

Server::Server(const ServerOptions& options)
    : options_(options), budget_cores_(CpuBudget(options.cpu_budget, static_cast<int>(std::thread::hardware_concurrency()))) {}

Result<std::unique_ptr<Server>> Server::Start(const ServerOptions& options) {
  if (options.db.empty()) return Status::InvalidArgument("--db must name an archive file");
  if (!(options.max_demo_seconds >= 1.0 && options.max_demo_seconds <= 7200.0)) {
    return Status::InvalidArgument("--max-demo-seconds must be in [1, 7200]");
  }
  if (options.tick_slice_us != 0 && (options.tick_slice_us < kMinSlice.count() || options.tick_slice_us > kMaxSlice.count())) {
    return Status::InvalidArgument("--tick-slice must be microseconds in [" + std::to_string(kMinSlice.count()) + ", " +
                                   std::to_string(kMaxSlice.count()) + "] or 0 (the kernel's default)");
  }
  if (!(options.cpu_budget == -1.0 || (options.cpu_budget >= 0.0 && options.cpu_budget <= 1024.0))) {
    return Status::InvalidArgument("--cpu-budget must be cores in [0, 1024] (0: no limit) or -1 (half the machine's cores)");
  }
  if (Status rt = CheckTickPriority(options); !rt.ok()) return rt;
  std::unique_ptr<Server> s(new Server(options));
  auto store = storage::OpenSqliteStore(options.db);
  if (!store.ok()) return store.status();
  s->store_ = *std::move(store);
  auto writer_store = storage::OpenSqliteStore(options.db);
  if (!writer_store.ok()) return writer_store.status();
  auto recorder = storage::Recorder::Start(*std::move(writer_store), {8192, 0.05});
  if (!recorder.ok()) return recorder.status();
  s->recorder_ = *std::move(recorder);
  proto::BusOptions bus_options = options.bus;
  bus_options.participant_name = kServerName;
  Server* self = s.get();
  bus_options.on_peer = [self, domain = options.bus.domain](const std::string& name, bool present) {
    if (name != kServerName) return;
    self->other_servers_ += present ? 1 : -1;
    if (present && self->serving_.load()) {
      spdlog::error("another virep-server appeared on DDS domain {}; it refuses to start beside this one", domain);
    }
  };
  auto bus = proto::Bus::Create(bus_options);
  if (!bus.ok()) return bus.status();
  s->bus_ = *std::move(bus);
  auto requests = s->bus_->MakeReader<msg::SessionRequest>(proto::Topic::kSessionRequest);
  auto replies = s->bus_->MakeWriter<msg::SessionReply>(proto::Topic::kSessionReply);
  auto poses = s->bus_->MakeReader<msg::HapticPose>(proto::Topic::kHapticPose);
  auto force = s->bus_->MakeWriter<msg::ForceFeedback>(proto::Topic::kForceFeedback);
  auto frames = s->bus_->MakeWriter<msg::SceneFrame>(proto::Topic::kSceneFrame);
  auto archive_requests = s->bus_->MakeReader<msg::ArchiveRequest>(proto::Topic::kArchiveRequest);
  auto archive_replies = s->bus_->MakeWriter<msg::ArchiveReply>(proto::Topic::kArchiveReply);
  for (const Status& st : {requests.status(), replies.status(), poses.status(), force.status(), frames.status(),
                           archive_requests.status(), archive_replies.status()}) {
    if (!st.ok()) return st;
  }
  s->archive_requests_ = *std::move(archive_requests);
  s->archive_replies_ = *std::move(archive_replies);
  s->requests_ = *std::move(requests);
  s->replies_ = *std::move(replies);
  s->poses_ = *std::move(poses);
  s->force_ = *std::move(force);
  s->frames_ = *std::move(frames);
  s->poses_->OnData([self] { self->OnPoses(); });
  // Lost liveliness is logged; the haptic loop's silence timeout decides (one detector, one
  // threshold, --silence-timeout).
  s->poses_->OnLivelinessLost([self](std::uint64_t writer) {
    std::lock_guard<std::mutex> lock(self->sessions_mu_);
    for (auto& [id, session] : self->sessions_) {
      if (session->writer_id() == writer) spdlog::warn("session {}: the station's pose writer lost liveliness", id);
    }
  });
  s->archive_requests_->OnData([self] {
    std::lock_guard<std::mutex> lock(self->wake_mu_);
    self->pending_ = true;
    self->wake_.notify_one();
  });
  s->requests_->OnData([self] {
    std::lock_guard<std::mutex> lock(self->wake_mu_);
    self->pending_ = true;
    self->wake_.notify_one();
  });
  VIREP_RETURN_IF_ERROR(CheckAloneOnDomain(s->other_servers_, *s->bus_, options.bus.domain));
  s->serving_ = true;
  s->LogBudget();
  return s;
}

Server::~Server() {
  // Commit what was recorded: open recordings end as interrupted, with their samples.
  std::vector<std::uint32_t> ids;
  for (const auto& [id, rec] : recordings_) ids.push_back(id);
  for (std::uint32_t id : ids) {
    LiveSession* s = nullptr;
    {
      std::lock_guard<std::mutex> lock(sessions_mu_);
      auto it = sessions_.find(id);
      if (it != sessions_.end()) s = it->second.get();
    }
    if (!s) continue;
    msg::SessionReply bye;
    bye.client_id(recordings_[id].client);
    bye.session_id(id);
    bye.correlation_id(0);
    bye = Error(bye, "the server is shutting down; the demonstration is stored as interrupted");
    s->Stop();
    EndRecording(s, storage::DemoStatus::kInterrupted);
    replies_->Write(bye);
  }
  spdlog::info("virep-server: {} poses for unknown sessions ignored", unknown_session_poses_.load());
  std::lock_guard<std::mutex> lock(sessions_mu_);
  sessions_.clear();
}

void Server::LogBudget() const {
  const unsigned cores = std::thread::hardware_concurrency();
  if (budget_cores_ == 0.0) {
    spdlog::warn("no CPU budget for sessions (--cpu-budget 0): too many sessions make every session's force late");
  } else if (budget_cores_ > static_cast<double>(cores)) {
    spdlog::warn("--cpu-budget {:.3f} is more than this machine's {} cores: sessions will be late before it refuses any",
                 budget_cores_, cores);
  } else {
    spdlog::info("sessions may take {:.3f} of this machine's {} cores (--cpu-budget)", budget_cores_, cores);
  }
}

void Server::UpdateSpinLocked() {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  const int limit = options_.spin_sessions >= 0 ? options_.spin_sessions : std::max(0, cores - 1);
  const bool spin = static_cast<int>(sessions_.size()) <= limit;
  for (auto& [id, s] : sessions_) s->SetSpin(spin);
}

void Server::OnPoses() {
  msg::HapticPose m;
  std::uint64_t writer = 0;
  while (poses_->Take(&m, &writer)) {
    std::lock_guard<std::mutex> lock(sessions_mu_);
    auto it = sessions_.find(m.session_id());
    if (it == sessions_.end()) {
      ++unknown_session_poses_;
      continue;
    }
    Result<proto::PoseIn> pose = proto::PoseFromWire(m);
    if (!pose.ok()) {
      it->second->CountRejectedPose();
      continue;
    }
    it->second->OfferPose(*pose, writer);
  }
}

void Server::Run(const std::atomic<bool>& stop) {
  while (!stop.load()) {
    {
      std::unique_lock<std::mutex> lock(wake_mu_);
      wake_.wait_for(lock, std::chrono::milliseconds(20), [&] { return pending_; });
      pending_ = false;
    }
    HandleRequests();
    HandleArchiveRequests();
    Housekeeping();
  }
}

void Server::HandleRequests() {
  msg::SessionRequest req;
  while (requests_->Take(&req)) {
    const msg::SessionReply reply = Handle(req);
    if (!reply.ok()) spdlog::warn("request {} from {}: {}", req.correlation_id(), req.client_id().to_string(), reply.error().to_string());
    replies_->Write(reply);
  }
}

msg::SessionReply Server::Handle(const msg::SessionRequest& req) {
  Result<proto::RequestKind> kind = proto::ValidateRequest(req);
  if (!kind.ok()) return Error(ReplyTo(req), kind.status().message());
  if (*kind == proto::RequestKind::kOpen) return Open(req);
  LiveSession* s = nullptr;
  {
    std::lock_guard<std::mutex> lock(sessions_mu_);
    auto it = sessions_.find(req.session_id());
    if (it != sessions_.end()) s = it->second.get();
  }
  if (!s) return Error(ReplyTo(req), "unknown session " + std::to_string(req.session_id()));
  switch (*kind) {
    case proto::RequestKind::kStart: return StartDemo(req, s);
    case proto::RequestKind::kStop: return StopDemo(req, s, false);
    case proto::RequestKind::kAbort: return StopDemo(req, s, true);
    case proto::RequestKind::kClose: {
      if (recordings_.count(s->id())) StopDemo(req, s, true);
      std::lock_guard<std::mutex> lock(sessions_mu_);
      const LoopStats& ls = s->stats();
      spdlog::info("session {} closed: poses rejected {}, out of order {}", req.session_id(), ls.poses_rejected.load(),
                   ls.poses_out_of_order.load());
      sessions_.erase(req.session_id());
      UpdateSpinLocked();
      return ReplyTo(req);
    }
    default: return Error(ReplyTo(req), "unexpected request");
  }
}

msg::SessionReply Server::Open(const msg::SessionRequest& req) {
  msg::SessionReply r = ReplyTo(req);
  {
    std::lock_guard<std::mutex> lock(sessions_mu_);
    if (static_cast<int>(sessions_.size()) >= options_.max_sessions) {
      return Error(r, "the server has its maximum of " + std::to_string(options_.max_sessions) + " sessions");
    }
  }
  // The session runs on the scene as the archive stores it (canonical JSON), so re-analysing
  // a stored demonstration uses the very same scene.
  Result<io::LoadedScene> given = io::ParseScene(req.scene_json(), "scene_json");
  if (!given.ok()) return Error(r, given.status().message());
  Result<io::LoadedScene> scene = io::ParseScene(given->canonical_json, "scene_json");
  if (!scene.ok()) return Error(r, scene.status().message());
  // The coupling follows the station's device (its stiffness, force and torque limits).
  Result<std::optional<dlo::HapticDevice>> device = proto::DeviceFromWire(req);
  if (!device.ok()) return Error(r, device.status().message());
  teach::PipelineParams params;
  if (*device) params.dlo = dlo::CouplingFor(**device, params.dlo);
  Result<double> step = MeasureStepSeconds(*scene, params);
  if (!step.ok()) return Error(r, step.status().message());
  const double cores = SessionCores(*step);
  double estimates = 0.0;
  std::size_t open = 0;
  {
    std::lock_guard<std::mutex> lock(sessions_mu_);
    for (const auto& [other, session] : sessions_) estimates += session->estimated_cores();
    open = sessions_.size();
  }
  const double taken = TakenCores(static_cast<int>(open), estimates, measured_cores_);
  if (!Fits(budget_cores_, taken, cores)) {
    char why[500];
    std::snprintf(why, sizeof why, "the server's CPU budget is taken: a session on this scene needs about %.3f cores "
                  "(its step takes %.0f us here), the %zu open sessions hold %.3f of the %.3f cores of --cpu-budget "
                  "(estimated %.3f, measured %.3f over the last second); every session's force would be late",
                  cores, *step * 1e6, open, taken, budget_cores_, estimates, measured_cores_);
    return Error(r, why);
  }
  const std::uint32_t id = next_id_++;
  auto session = LiveSession::Open(id, *std::move(scene), Outputs{force_.get(), frames_.get()}, options_.silence_timeout,
                                   MaxDemoSamples(options_), cores, params,
                                   TickScheduling{std::chrono::microseconds(options_.tick_slice_us), options_.tick_priority});
  if (!session.ok()) return Error(r, session.status().message());
  {
    std::lock_guard<std::mutex> lock(sessions_mu_);
    sessions_[id] = *std::move(session);
    UpdateSpinLocked();
  }
  spdlog::info("session {} opened on scene '{}' for {} (about {:.3f} cores, a step {:.0f} us; sessions {:.3f} of {}); "
               "coupling {}", id, sessions_[id]->scene().scene.name(), req.client_id().to_string(), cores, *step * 1e6,
               taken + cores, budget_cores_ > 0.0 ? fmt::format("{:.3f} cores", budget_cores_) : std::string("no limit"),
               CouplingText(params.dlo, device->has_value()));
  r.session_id(id);
  return r;
}

msg::SessionReply Server::StartDemo(const msg::SessionRequest& req, LiveSession* s) {
  msg::SessionReply r = ReplyTo(req);
  if (recordings_.count(s->id())) return Error(r, "session " + std::to_string(s->id()) + " is already recording");
  // The station reset its device before asking: a pose still in flight from before would
  // start the demonstration elsewhere.
  constexpr double kFirstPoseTimeout = 1.0;  // s
  if (!s->WaitForPose(req.from_seq(), kFirstPoseTimeout)) {
    return Error(r, "no pose " + std::to_string(req.from_seq()) + " from the station within " +
                        std::to_string(kFirstPoseTimeout).substr(0, 3) + " s of its start request");
  }
  Result<std::int64_t> scene_id = store_->PutScene(s->scene().scene.name(), s->scene().canonical_json, s->scene().sha256);
  if (!scene_id.ok()) return Error(r, scene_id.status().message());
  storage::NewDemonstration nd;
  nd.scene_id = *scene_id;
  nd.operator_name = req.operator_name().to_string();
  nd.started = UnixNow();
  nd.parameters = storage::ParamsToJson(s->teaching().params());
  nd.source = "live";
  nd.status = storage::DemoStatus::kRecording;
  Result<std::int64_t> demo = store_->CreateDemonstration(nd);
  if (!demo.ok()) return Error(r, demo.status().message());
  Result<storage::RecorderStream*> stream = recorder_->AddStream(*demo);
  if (!stream.ok()) return Error(r, stream.status().message());
  recordings_[s->id()] = Recording{*demo, req.client_id().to_string(), s->LoopCpuSeconds(), std::chrono::steady_clock::now(),
                                   s->stats().lateness.Snapshot()};
  s->Start(*stream);
  spdlog::info("session {}: demonstration {} recording", s->id(), *demo);
  r.demonstration_id(*demo);
  return r;
}

std::int64_t Server::EndRecording(LiveSession* s, storage::DemoStatus status) {
  const Recording rec = recordings_[s->id()];
  recordings_.erase(s->id());
  storage::StreamStats stats;
  const double ended = UnixNow();
  Status st = recorder_->Finish(s->stream(), status, ended, &stats);
  if (!st.ok()) spdlog::error("demonstration {}: recording failed: {}", rec.demo, st.ToString());
  if (Status f = store_->FinishDemonstration(rec.demo, st.ok() ? status : storage::DemoStatus::kInterrupted, ended);
      !f.ok()) {
    spdlog::error("demonstration {}: {}", rec.demo, f.ToString());
  }
  const LoopStats& ls = s->stats();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - rec.started).count();
  const double loop_cores = wall > 0.0 ? (s->LoopCpuSeconds() - rec.loop_cpu0) / wall : 0.0;
  const LatenessCounts late = ls.lateness.Snapshot() - rec.lateness0;
  spdlog::info("session {}: demonstration {} {} with {} samples ({} dropped); poses rejected {}, out of order {}; "
               "tick lateness p50 {:.3f} p99 {:.3f} ms; late ticks {} of {}, stalls {}, polled waits {}; {:.0f} ms "
               "behind real time; loop {:.3f} cores{} (estimated {:.3f} with the DDS threads' share)",
               s->id(), rec.demo, storage::ToString(status), stats.committed, stats.dropped, ls.poses_rejected.load(),
               ls.poses_out_of_order.load(), late.QuantileMs(0.5), late.QuantileMs(0.99), ls.late_ticks.load(),
               ls.ticks.load(), ls.stalls.load(),
               ls.spins.load(), s->behind_real_time_ms(), loop_cores, ls.spins.load() > 0 ? " with its polling" : "",
               s->estimated_cores());
  WarnIfLate(s->id(), rec.demo, late);
  return rec.demo;
}

msg::SessionReply Server::StopDemo(const msg::SessionRequest& req, LiveSession* s, bool abort) {
  msg::SessionReply r = ReplyTo(req);
  if (!recordings_.count(s->id())) return Error(r, "session " + std::to_string(s->id()) + " is not recording");
  s->Stop();
  const bool interrupted = s->state() == LiveSession::State::kInterrupted;
  const std::int64_t demo =
      EndRecording(s, abort || interrupted ? storage::DemoStatus::kInterrupted : storage::DemoStatus::kComplete);
  r.demonstration_id(demo);
  if (abort || interrupted) return interrupted && !abort ? Error(r, "the demonstration was interrupted") : r;
  return AnalyseAndStore(s, demo, r);
}

msg::SessionReply Server::AnalyseAndStore(LiveSession* s, std::int64_t demo, msg::SessionReply r) {
  Result<teach::AnalysisResult> analysis = s->teaching().Finish("archive:" + std::to_string(demo), "");
  if (!analysis.ok()) {
    const bool full = analysis.status().code() == StatusCode::kResourceExhausted;
    return Error(r, "demonstration " + std::to_string(demo) + " stored, not analysed: " + analysis.status().message() +
                        (full ? "; `virep archive reanalyze " + std::to_string(demo) + "` analyses the stored samples"
                              : std::string()));
  }
  std::int64_t program = 0;
  Status st = store_->InTransaction([&]() -> Status {
    Result<std::int64_t> p = storage::StoreAnalysis(*store_, demo, *analysis, s->teaching().params(), std::nullopt);
    if (!p.ok()) return p.status();
    program = *p;
    return Status::Ok();
  });
  if (!st.ok()) {
    return Error(r, "demonstration " + std::to_string(demo) + " stored; program not stored: " + st.message() +
                        "; `virep archive reanalyze " + std::to_string(demo) + "` analyses the stored samples");
  }
  r.program_id(program);
  AddOverloadWarning(*s, &*analysis);
  if (s->state() == LiveSession::State::kFull) {
    char line[200];
    std::snprintf(line, sizeof line, "the demonstration filled the session (--max-demo-seconds %g): it ends after "
                  "%ld samples, later motion was not recorded", options_.max_demo_seconds, analysis->samples);
    analysis->warnings.insert(analysis->warnings.begin(), line);
  }
  std::string summary = io::AnalysisToText(*analysis);
  if (summary.size() > proto::kMaxSummary) summary.resize(proto::kMaxSummary);
  r.summary(summary);
  return r;
}

void Server::HandleArchiveRequests() {
  msg::ArchiveRequest req;
  while (archive_requests_->Take(&req)) archive_replies_->Write(RunArchive(req));
}

// Runs `virep archive|program ...` on this server's archive, output captured. What would touch
// the server's file system on a client's behalf (import FILE, export --out FILE) or another
// archive (--db) is refused.
msg::ArchiveReply Server::RunArchive(const msg::ArchiveRequest& req) {
  msg::ArchiveReply r;
  r.client_id(req.client_id());
  r.correlation_id(req.correlation_id());
  std::vector<std::string> args;
  for (const auto& a : req.args()) args.push_back(a.to_string());
  const auto refuse = [&](const std::string& why) {
    r.exit_code(2);
    r.errors("virep: " + why + "\n");
    return r;
  };
  if (args.empty() || args[0] != "archive") return refuse("over --server only `archive ...` and `program ...` commands run");
  for (const std::string& a : args) {
    for (const char* option : {"--db", "--out", "--program", "--cell"}) {
      if (a == option || a.rfind(std::string(option) + "=", 0) == 0) {
        return refuse(std::string(option) + " is not available over --server (the server's archive and files)");
      }
    }
  }
  if (args.size() > 1 && args[0] == "archive" && args[1] == "import") {
    return refuse("import reads a file: run it where the file is, against the archive file");
  }
  std::vector<std::string> local(args.begin() + 1, args.end());
  local.push_back("--db");
  local.push_back(options_.db);
  const cli::CapturedCommand c =
      cli::RunArchiveCommandCaptured(local, "remote client " + req.client_id().to_string(), proto::kMaxArchiveOutput);
  const int code = c.exit_code;
  r.exit_code(code);
  r.output(c.output);
  r.errors(c.errors);
  spdlog::info("archive request from {}: {} -> exit {}", req.client_id().to_string(), args.size() > 1 ? args[1] : args[0], code);
  return r;
}

void Server::WarnIfLate(std::uint32_t session, std::int64_t demo, const LatenessCounts& late) const {
  const std::string why = LatenessWarning(late, options_.tick_priority > 0);
  if (!why.empty()) spdlog::warn("session {}: demonstration {} {}", session, demo, why);
}

LatenessCounts Server::TickLateness() {
  LatenessCounts all;
  std::lock_guard<std::mutex> lock(sessions_mu_);
  for (const auto& [id, s] : sessions_) all += s->stats().lateness.Snapshot();
  return all;
}

void Server::MeasureCpu() {
  const auto now = std::chrono::steady_clock::now();
  if (cpu_mark_ >= 0.0 && now - cpu_mark_time_ < std::chrono::seconds(1)) return;
  const double cpu = ProcessCpuSeconds();
  if (cpu_mark_ >= 0.0) measured_cores_ = (cpu - cpu_mark_) / std::chrono::duration<double>(now - cpu_mark_time_).count();
  cpu_mark_ = cpu;
  cpu_mark_time_ = now;
  // Admitted sessions that cost more than their estimates (a cable pressed onto more faces than
  // at its grasp) are not ended, but the operators' late forces are said.
  constexpr double kOverBudget = 1.1;
  std::size_t open = 0;
  {
    std::lock_guard<std::mutex> lock(sessions_mu_);
    open = sessions_.size();
  }
  const bool over = budget_cores_ > 0.0 && open > 0 && measured_cores_ > kOverBudget * budget_cores_;
  if (over && !over_budget_) {
    spdlog::warn("the {} sessions take {:.3f} cores, more than --cpu-budget {:.3f}: their forces may be late; no "
                 "session is admitted until they take less", open, measured_cores_, budget_cores_);
  } else if (!over && over_budget_) {
    spdlog::info("the sessions take {:.3f} cores again, within --cpu-budget {:.3f}", measured_cores_, budget_cores_);
  }
  over_budget_ = over;
}

void Server::Housekeeping() {
  MeasureCpu();
  std::vector<LiveSession*> lost, full;
  {
    std::lock_guard<std::mutex> lock(sessions_mu_);
    for (auto& [id, s] : sessions_) {
      if (!recordings_.count(id)) continue;
      if (s->state() == LiveSession::State::kInterrupted) lost.push_back(s.get());
      if (s->state() == LiveSession::State::kFull) full.push_back(s.get());
    }
  }
  // A full demonstration ends as a stop would; the station learns it from a note.
  for (LiveSession* s : full) {
    msg::SessionReply note = NoteTo(recordings_[s->id()].client, s->id());
    const std::int64_t demo = EndRecording(s, storage::DemoStatus::kComplete);
    spdlog::warn("session {}: demonstration {} filled the session ({} samples, --max-demo-seconds) and ended there",
                 s->id(), demo, s->teaching().trace().size());
    note.demonstration_id(demo);
    replies_->Write(AnalyseAndStore(s, demo, note));
  }
  for (LiveSession* s : lost) {
    const std::string client = recordings_[s->id()].client;
    const std::int64_t demo = EndRecording(s, storage::DemoStatus::kInterrupted);
    spdlog::warn("session {}: client {} went silent ({:.1f} ms after its last pose); demonstration {} interrupted, "
                 "samples kept", s->id(), client, s->silence_detected_ms(), demo);
    msg::SessionReply note = NoteTo(client, s->id());
    note.demonstration_id(demo);
    replies_->Write(Error(note, "the demonstration was interrupted: no pose for too long"));
  }
}

}  // namespace virep::server
