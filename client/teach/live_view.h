// The station's 3D view (issue 13): serves the view page on loopback with the session's scene
// and pushes the server's scene frames (at most about 60 a second, only the newest) and the
// station's status as server-sent events. Its own thread and DDS reader: nothing of it runs
// on the 1 kHz haptic loop, which only stores its status in atomics.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "client/teach/device.h"
#include "client/teach/safety.h"
#include "client/viewer/event_hub.h"
#include "client/viewer/http_view.h"
#include "common/base/status.h"
#include "common/io/scene_io.h"
#include "proto/dds/bus.h"
#include "proto/gen/Virep.h"

namespace virep::client {

/// What the station shows besides frames; written by the station, read by the view.
struct StationStatus {
  enum Phase : int { kConnecting, kOpen, kRecording, kFinishing, kStored, kFailed, kAborted };
  enum Command : int { kNone, kStart, kStop, kAbort, kOpenScene };
  std::atomic<std::uint32_t> session{0};
  std::atomic<long long> demonstration{0};
  std::atomic<int> phase{kConnecting};
  std::atomic<int> safety{static_cast<int>(SafetyState::kTripped)};
  std::atomic<long> passivity_periods{0};
  std::atomic<bool> passivity_active{false};
  /// The page may start demonstrations (else only the station's own flow does).
  bool page_starts{false};
  /// A command from the page, taken (exchanged with kNone) by the station's main thread.
  std::atomic<int> command{kNone};
  /// kOpenScene's scene (validated), and the outcome of the last one for the page.
  std::mutex scene_mu;
  std::string pending_scene;
  std::string message;
};

class LiveView {
 public:
  /// Binds the page's address and starts pushing. The page's controls (POST /api/control:
  /// start, stop, abort; POST /api/device: the virtual device's twist, when `device` is one)
  /// set `status->command`. @returns ViewServer::Start's errors.
  static Result<std::unique_ptr<LiveView>> Start(proto::Bus& bus, const io::LoadedScene& scene,
                                                 const std::string& station_name, const viewer::ServeOptions& options,
                                                 StationStatus* status, VirtualDevice* device);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;
  std::string url() const { return server_->url(); }
  /// Waits until a page is connected, at most `seconds`. @returns whether one is.
  bool WaitForViewer(double seconds) const;
  /// The station opened another scene: a new page, and open pages reload.
  void SetScene(const io::LoadedScene& scene);
  /// The view shows session `id`'s frames from now on (its reader's session filter).
  Status SetSession(std::uint32_t id) { return frames_->SetSession(id); }
  void Stop();

 private:
  LiveView(std::unique_ptr<proto::Reader<msg::SceneFrame>> frames, StationStatus* status, VirtualDevice* device);
  void Loop();
  std::pair<int, std::string> Control(const std::string& body);
  std::pair<int, std::string> Twist(const std::string& body);
  std::pair<int, std::string> OpenScene(const std::string& body);
  std::string Document(const io::LoadedScene& scene) const;
  std::unique_ptr<proto::Reader<msg::SceneFrame>> frames_;
  StationStatus* status_;
  VirtualDevice* device_;
  std::string station_name_;
  viewer::EventHub hub_;
  std::unique_ptr<viewer::ViewServer> server_;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

/// One scene frame as the page draws it (the shape of a virep-review/1 frame; `sample` is the
/// server's tick), one line of JSON.
std::string FrameToViewJson(const msg::SceneFrame& frame);

}  // namespace virep::client
