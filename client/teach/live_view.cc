#include "client/teach/live_view.h"

#include <chrono>

#include <nlohmann/json.hpp>

#include "client/viewer/page.h"
#include "common/io/scene_io.h"

namespace virep::client {

namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr auto kFramePeriod = std::chrono::milliseconds(16);   // about 60 Hz
constexpr auto kStatusPeriod = std::chrono::milliseconds(100);

template <typename Array>
Json Triple(const Array& a, size_t at = 0) {
  return Json::array({a[at], a[at + 1], a[at + 2]});
}

const char* PhaseName(int phase) {
  switch (phase) {
    case StationStatus::kConnecting: return "connecting";
    case StationStatus::kOpen: return "session open";
    case StationStatus::kRecording: return "recording";
    case StationStatus::kFinishing: return "finishing";
    case StationStatus::kStored: return "stored";
    case StationStatus::kAborted: return "aborted";
    default: return "failed";
  }
}

std::string StatusJson(StationStatus& s) {
  const auto safety = static_cast<SafetyState>(s.safety.load());
  Json j = {{"session", s.session.load()},
                  {"demonstration", s.demonstration.load()},
                  {"phase", PhaseName(s.phase.load())},
                  {"recording", s.phase.load() == StationStatus::kRecording},
                  {"safety", SafetyStateName(safety)},
                  {"forces_enabled", safety != SafetyState::kTripped},
                  {"passivity_active", s.passivity_active.load()},
                  {"passivity_periods", s.passivity_periods.load()}};
  {
    std::lock_guard<std::mutex> lock(s.scene_mu);
    j["message"] = s.message;
  }
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace

std::string FrameToViewJson(const msg::SceneFrame& f) {
  Json nodes = Json::array(), contacts = Json::array();
  const auto& n = f.nodes();
  for (size_t i = 0; i + 2 < n.size(); i += 3) nodes.push_back(Triple(n, i));
  for (const auto& c : f.contacts()) {
    // The label is "CLASS,OBJECT" (proto/sim_wire.cc).
    const std::string label = c.label().to_string();
    const size_t comma = label.rfind(',');
    contacts.push_back({{"p", Triple(c.point())},
                        {"n", Triple(c.normal())},
                        {"class", label.substr(0, comma)},
                        {"object", comma == std::string::npos ? 0 : std::atoi(label.c_str() + comma + 1)}});
  }
  const auto& q = f.gripper_orientation();
  const Json j = {{"sample", f.tick()},
                  {"t", f.t()},
                  {"nodes", nodes},
                  {"gripper", {{"p", Triple(f.gripper_position())}, {"q", Json::array({q[0], q[1], q[2], q[3]})}}},
                  {"device", {{"p", Triple(f.device_position())}}},
                  {"force", Triple(f.force())},
                  {"contacts", contacts},
                  {"state", f.state().to_string()},
                  {"recording", f.recording()}};
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

LiveView::LiveView(std::unique_ptr<proto::Reader<msg::SceneFrame>> frames, StationStatus* status,
                   VirtualDevice* device)
    : frames_(std::move(frames)), status_(status), device_(device) {}

namespace {
std::pair<int, std::string> Reply(int code, const std::string& what) {
  return {code, Json{{code == 200 ? "ok" : "error", what}}.dump(-1, ' ', false, Json::error_handler_t::replace)};
}
constexpr size_t kMaxControlBody = 4096;
constexpr size_t kMaxSceneBody = viewer::ViewServer::kMaxRequestBody;
}  // namespace

// The body is a scene file (virep-scene/1); checked here, opened by the station's main thread.
std::pair<int, std::string> LiveView::OpenScene(const std::string& body) {
  if (!status_->page_starts) return Reply(409, "this station runs its one replay (start it with --control-from-view)");
  if (body.size() > kMaxSceneBody) return Reply(413, "scene too large");
  const int phase = status_->phase.load();
  if (phase == StationStatus::kRecording || phase == StationStatus::kFinishing || phase == StationStatus::kConnecting) {
    return Reply(409, std::string("cannot open a scene while ") + PhaseName(phase));
  }
  Result<io::LoadedScene> scene = io::ParseScene(body, "the scene");
  if (!scene.ok()) return Reply(400, scene.status().message());
  {
    std::lock_guard<std::mutex> lock(status_->scene_mu);
    status_->pending_scene = body;
  }
  int none = StationStatus::kNone;
  if (!status_->command.compare_exchange_strong(none, StationStatus::kOpenScene)) {
    return Reply(409, "another command is pending");
  }
  return Reply(200, "opening " + scene->scene.name());
}

std::string LiveView::Document(const io::LoadedScene& scene) const {
  const Json controls = {{"start", status_->page_starts}, {"virtual_device", device_ != nullptr}};
  return "{\"format\":\"virep-live/1\",\"station\":" + Json(station_name_).dump() +
         ",\"controls\":" + controls.dump() + ",\"scene\":" + io::SceneViewToJson(scene.scene, scene.sha256) + "}";
}

void LiveView::SetScene(const io::LoadedScene& scene) {
  server_->SetPage(viewer::ViewPage(Document(scene)));
  hub_.Publish("hello", Json{{"scene_sha256", scene.sha256}}.dump());
}

// {"command": "start" | "stop" | "abort"}: accepted when it makes sense in the current phase.
std::pair<int, std::string> LiveView::Control(const std::string& body) {
  if (body.size() > kMaxControlBody) return Reply(413, "request too large");
  const Json j = Json::parse(body, nullptr, false);
  if (!j.is_object() || !j.contains("command") || !j["command"].is_string()) {
    return Reply(400, "expected {\"command\": \"start\" | \"stop\" | \"abort\"}");
  }
  const std::string c = j["command"].get<std::string>();
  const int phase = status_->phase.load();
  const bool recording = phase == StationStatus::kRecording;
  int command = StationStatus::kNone;
  if (c == "start") {
    if (!status_->page_starts) return Reply(409, "this station starts its demonstrations itself (replay)");
    if (phase == StationStatus::kConnecting || recording || phase == StationStatus::kFinishing) {
      return Reply(409, std::string("cannot start while ") + PhaseName(phase));
    }
    command = StationStatus::kStart;
  } else if (c == "stop" || c == "abort") {
    if (!recording) return Reply(409, "no demonstration is recording");
    command = c == "stop" ? StationStatus::kStop : StationStatus::kAbort;
  } else {
    return Reply(400, "unknown command (start, stop, abort)");
  }
  int none = StationStatus::kNone;
  if (!status_->command.compare_exchange_strong(none, command)) return Reply(409, "another command is pending");
  return Reply(200, c);
}

// {"v": [vx, vy, vz], "w": [wx, wy, wz], "grip": bool}: world frame, m/s and rad/s.
std::pair<int, std::string> LiveView::Twist(const std::string& body) {
  if (device_ == nullptr) return Reply(409, "the station's device is not the virtual one (--device virtual)");
  if (body.size() > kMaxControlBody) return Reply(413, "request too large");
  const Json j = Json::parse(body, nullptr, false);
  auto vec = [&](const char* key, Eigen::Vector3d* out) {
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3) return false;
    for (int k = 0; k < 3; ++k) {
      if (!j[key][k].is_number()) return false;
      (*out)[k] = j[key][k].get<double>();
    }
    return true;
  };
  Eigen::Vector3d v, w;
  if (!j.is_object() || !vec("v", &v) || !vec("w", &w) || (j.contains("grip") && !j["grip"].is_boolean())) {
    return Reply(400, "expected {\"v\": [3 numbers], \"w\": [3 numbers], \"grip\": true|false}");
  }
  Result<bool> capped = device_->SetTwist(v, w, j.value("grip", true));
  if (!capped.ok()) return Reply(400, capped.status().message());
  return Reply(200, *capped ? "capped to the device's speed limits" : "moving");
}

LiveView::~LiveView() { Stop(); }

Result<std::unique_ptr<LiveView>> LiveView::Start(proto::Bus& bus, const io::LoadedScene& scene,
                                                  const std::string& station_name, const viewer::ServeOptions& options,
                                                  StationStatus* status, VirtualDevice* device) {
  auto frames = bus.MakeSessionReader<msg::SceneFrame>(proto::Topic::kSceneFrame);
  if (!frames.ok()) return frames.status();
  std::unique_ptr<LiveView> view(new LiveView(*std::move(frames), status, device));
  view->station_name_ = station_name;
  const std::string doc = view->Document(scene);
  view->hub_.Publish("hello", Json{{"scene_sha256", scene.sha256}}.dump());
  LiveView* v = view.get();
  std::vector<viewer::PostRoute> posts = {
      {"/api/control", [v](const std::string& body) { return v->Control(body); }},
      {"/api/device", [v](const std::string& body) { return v->Twist(body); }},
      {"/api/scene", [v](const std::string& body) { return v->OpenScene(body); }}};
  auto server = viewer::ViewServer::Start(options, viewer::ViewPage(doc), &view->hub_, std::move(posts));
  if (!server.ok()) return server.status();
  view->server_ = *std::move(server);
  view->thread_ = std::thread([v] { v->Loop(); });
  return view;
}

// Takes every frame, keeps the session's newest, and publishes at most one per frame period.
void LiveView::Loop() {
  msg::SceneFrame frame, latest;
  bool fresh = false;
  auto next_frame = Clock::now(), next_status = Clock::now();
  while (!quit_.load()) {
    while (frames_->Take(&frame)) {
      if (frame.session_id() != status_->session.load()) continue;
      latest = frame;
      fresh = true;
    }
    const auto now = Clock::now();
    if (fresh && now >= next_frame) {
      hub_.Publish("frame", FrameToViewJson(latest));
      fresh = false;
      next_frame = now + kFramePeriod;
    }
    if (now >= next_status) {
      hub_.Publish("status", StatusJson(*status_));  // also the page's heartbeat
      next_status = now + kStatusPeriod;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(4));
  }
}

bool LiveView::WaitForViewer(double seconds) const {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (server_->viewers() == 0 && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return server_->viewers() > 0;
}

void LiveView::Stop() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
  if (server_) server_->Stop();
}

}  // namespace virep::client
