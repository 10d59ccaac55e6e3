// The latest value of each live event (a scene frame, the station's status) for the view's
// server-sent events. Publishing replaces the value: a viewer that falls behind gets the newest
// frame, never a queue of stale ones, and a slow viewer never slows the publisher.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace virep::viewer {

class EventHub {
 public:
  using Event = std::pair<std::string, std::string>;  ///< name, data (one line of JSON)

  /// Replaces the latest value of event `name`. Never blocks on viewers.
  void Publish(const std::string& name, std::string data);
  /// Waits up to `timeout` for events newer than `*seen` and returns them (empty on timeout);
  /// advances `*seen`. @returns false once closed.
  bool Next(std::uint64_t* seen, std::vector<Event>* out, std::chrono::milliseconds timeout);
  /// Wakes every waiting viewer for good (server shutdown).
  void Close();

 private:
  struct Slot {
    std::string name, data;
    std::uint64_t version{0};
  };
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Slot> slots_;
  std::uint64_t version_{0};
  bool closed_{false};
};

}  // namespace virep::viewer
