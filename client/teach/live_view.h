// The station's 3D view (issue 13): serves the view page on loopback with the session's scene
// and pushes the server's scene frames (at most about 60 a second, only the newest) and the
// station's status as server-sent events. Its own thread and DDS reader: nothing of it runs
// on the 1 kHz haptic loop, which only stores its status in atomics.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "client/teach/safety.h"
#include "client/viewer/event_hub.h"
#include "client/viewer/http_view.h"
#include "common/base/status.h"
#include "proto/dds/bus.h"
#include "proto/gen/Virep.h"

namespace virep::client {

/// What the station shows besides frames; written by the station, read by the view.
struct StationStatus {
  enum Phase : int { kConnecting, kOpen, kRecording, kFinishing, kStored, kFailed };
  std::atomic<std::uint32_t> session{0};
  std::atomic<long long> demonstration{0};
  std::atomic<int> phase{kConnecting};
  std::atomic<int> safety{static_cast<int>(SafetyState::kTripped)};
  std::atomic<long> passivity_periods{0};
  std::atomic<bool> passivity_active{false};
};

class LiveView {
 public:
  /// Parses the scene (for its geometry), binds the page's address and starts pushing.
  /// @returns the scene's or ViewServer::Start's errors.
  static Result<std::unique_ptr<LiveView>> Start(proto::Bus& bus, const std::string& scene_json,
                                                 const std::string& station_name, const viewer::ServeOptions& options,
                                                 const StationStatus* status);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;
  std::string url() const { return server_->url(); }
  /// Waits until a page is connected, at most `seconds`. @returns whether one is.
  bool WaitForViewer(double seconds) const;
  void Stop();

 private:
  LiveView(std::unique_ptr<proto::Reader<msg::SceneFrame>> frames, const StationStatus* status);
  void Loop();
  std::unique_ptr<proto::Reader<msg::SceneFrame>> frames_;
  const StationStatus* status_;
  viewer::EventHub hub_;
  std::unique_ptr<viewer::ViewServer> server_;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

/// One scene frame as the page draws it (the shape of a virep-review/1 frame; `sample` is the
/// server's tick), one line of JSON.
std::string FrameToViewJson(const msg::SceneFrame& frame);

}  // namespace virep::client
