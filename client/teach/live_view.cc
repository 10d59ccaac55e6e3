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
    default: return "failed";
  }
}

std::string StatusJson(const StationStatus& s) {
  const auto safety = static_cast<SafetyState>(s.safety.load());
  const Json j = {{"session", s.session.load()},
                  {"demonstration", s.demonstration.load()},
                  {"phase", PhaseName(s.phase.load())},
                  {"recording", s.phase.load() == StationStatus::kRecording},
                  {"safety", SafetyStateName(safety)},
                  {"forces_enabled", safety != SafetyState::kTripped},
                  {"passivity_active", s.passivity_active.load()},
                  {"passivity_periods", s.passivity_periods.load()}};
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

LiveView::LiveView(std::unique_ptr<proto::Reader<msg::SceneFrame>> frames, const StationStatus* status)
    : frames_(std::move(frames)), status_(status) {}

LiveView::~LiveView() { Stop(); }

Result<std::unique_ptr<LiveView>> LiveView::Start(proto::Bus& bus, const std::string& scene_json,
                                                  const std::string& station_name, const viewer::ServeOptions& options,
                                                  const StationStatus* status) {
  Result<io::LoadedScene> scene = io::ParseScene(scene_json, "scene");
  if (!scene.ok()) return scene.status();
  auto frames = bus.MakeReader<msg::SceneFrame>(proto::Topic::kSceneFrame);
  if (!frames.ok()) return frames.status();
  std::unique_ptr<LiveView> view(new LiveView(*std::move(frames), status));
  const std::string doc = "{\"format\":\"virep-live/1\",\"station\":" + Json(station_name).dump() +
                          ",\"scene\":" + io::SceneViewToJson(scene->scene, scene->sha256) + "}";
  view->hub_.Publish("hello", Json{{"scene_sha256", scene->sha256}}.dump());
  auto server = viewer::ViewServer::Start(options, viewer::ViewPage(doc), &view->hub_);
  if (!server.ok()) return server.status();
  view->server_ = *std::move(server);
  view->thread_ = std::thread([v = view.get()] { v->Loop(); });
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
