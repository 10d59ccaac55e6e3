// The DDS adapter: one participant per process on the loopback profile (or an explicit XML
// profile), and typed writers and readers of the ViRep topics (architecture.md §5) with the QoS
// of reliability-and-security.md §2.2. Fast DDS headers stay in bus.cc; callers see the
// generated message types (virep::msg::*) and these small classes.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/base/check.h"
#include "common/base/status.h"

namespace virep::proto {

/// The logical topics; wire names follow the ROS 2 mangling (rt/, rq/, rr/).
enum class Topic { kSessionRequest, kSessionReply, kHapticPose, kForceFeedback, kSceneFrame, kArchiveRequest, kArchiveReply };
const char* WireName(Topic topic);

struct BusOptions {
  int domain{0};
  /// Empty: the built-in loopback profile (UDPv4 on 127.0.0.1 only, unicast discovery with
  /// initial peer 127.0.0.1, no multicast anywhere). Otherwise an XML file whose default
  /// participant profile is used (deploy/dds/*.xml); a file that does not load is an error.
  std::string profile_file;
  std::string participant_name{"virep"};
  /// Called from a DDS thread when another participant of the domain is discovered (true) or
  /// leaves or is dropped (false), with its name (virep-server looks for other servers).
  std::function<void(const std::string& name, bool present)> on_peer;
};

/// Events of a reader, counted (safe to read from any thread).
struct ReaderCounters {
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> deadline_missed{0};
  std::atomic<std::uint64_t> liveliness_lost{0};
  std::atomic<int> matched{0};
};

template <typename T>
class Writer {
 public:
  VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(Writer)
  ~Writer();
  /// Publishes one sample; false if DDS refused it.
  bool Write(const T& sample);
  int matched() const;
  struct Impl;
  explicit Writer(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

template <typename T>
class Reader {
 public:
  VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(Reader)
  ~Reader();
  /// Takes the next sample, if any; `writer_id` (optional) receives an id of the writer that
  /// sent it (stable per remote writer).
  bool Take(T* sample, std::uint64_t* writer_id = nullptr);
  /// Called from the DDS thread when data arrives (set before data can arrive).
  void OnData(std::function<void()> callback);
  /// Called from the DDS thread with the writer id when a writer's liveliness is lost.
  void OnLivelinessLost(std::function<void(std::uint64_t writer_id)> callback);
  /// A session reader (Bus::MakeSessionReader) takes session `id`'s samples from now on.
  /// @returns InvalidArgument for any other reader.
  Status SetSession(std::uint32_t id);
  const ReaderCounters& counters() const;
  struct Impl;
  explicit Reader(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

/// One DDS participant. Thread safety: writers and readers may be used from different threads;
/// one thread per writer or reader at a time.
class Bus {
 public:
  VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(Bus)
  ~Bus();
  static Result<std::unique_ptr<Bus>> Create(const BusOptions& options);
  template <typename T>
  Result<std::unique_ptr<Writer<T>>> MakeWriter(Topic topic);
  template <typename T>
  Result<std::unique_ptr<Reader<T>>> MakeReader(Topic topic);
  /// A reader of one session's samples on a topic keyed by session_id (force feedback, scene
  /// frames): a content filter "session_id = %0", which the server's writers apply before they
  /// send (Fast DDS writer-side filtering), so a station is sent its session's stream only, not
  /// every session's. It takes nothing until SetSession (no session has id 0).
  template <typename T>
  Result<std::unique_ptr<Reader<T>>> MakeSessionReader(Topic topic);
  /// Seconds between this participant's discovery announcements (every peer announces itself
  /// at least this often once discovered; a first announcement can be missed) and of its lease
  /// (a peer that died unannounced is forgotten after it).
  double announcement_period() const;
  double lease() const;
  struct Impl;

 private:
  explicit Bus(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace virep::proto
