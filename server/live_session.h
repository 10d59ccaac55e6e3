// One live teaching session: the scene, the core's TeachingSession and the 1 kHz haptic loop
// thread that drives it on the server's clock (fixed step, the latest pose held). The loop
// never allocates, logs or waits on I/O: it publishes force feedback every tick and a scene
// frame every 16th, and pushes every recorded step into the recorder's ring.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/io/scene_io.h"
#include "common/teach/session.h"
#include "proto/dds/bus.h"
#include "proto/sim_wire.h"
#include "server/tick_lateness.h"
#include "storage/recorder.h"

namespace virep::server {

struct Outputs {
  proto::Writer<msg::ForceFeedback>* force{nullptr};
  proto::Writer<msg::SceneFrame>* frame{nullptr};
};

struct LoopStats {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> late_ticks{0};       ///< More than 2 ms after the previous tick.
  std::atomic<std::uint64_t> stalls{0};           ///< Fell more than 100 ticks behind: not made up.
  std::atomic<std::uint64_t> poses_rejected{0};   ///< Invalid on the wire.
  std::atomic<std::uint64_t> poses_out_of_order{0};
  std::atomic<std::uint64_t> recorder_dropped{0};
  std::atomic<std::uint64_t> spins{0};            ///< Waits that polled for the pose (spin mode).
  LatenessHistogram lateness;                     ///< Every tick's start after it was due.
};

/// How a session's loop thread asks to be scheduled (scheduling.h).
struct TickScheduling {
  std::chrono::microseconds slice{0};  ///< A normal thread's slice (0: the kernel's default).
  int priority{0};                     ///< SCHED_FIFO priority; 0: a normal thread on `slice`.
};

class LiveSession {
 public:
  VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(LiveSession)
  /// kFull: the demonstration filled the session's trace and ended at its last sample (the
  /// loop records no more; the request thread stores and analyses it).
  enum class State { kIdle, kStarting, kRecording, kStopping, kInterrupted, kFull };

  /// A demonstration holds at most `max_samples` samples (1 ms each). @returns InvalidArgument
  /// for an unusable scene or limit.
  /// `estimated_cores`: what the server's admission estimated the session to take; `params`:
  /// the pipeline's (the coupling of the station's device); `scheduling`: what the loop's thread
  /// asks the kernel for.
  static Result<std::unique_ptr<LiveSession>> Open(std::uint32_t id, io::LoadedScene scene, Outputs outputs,
                                                   double silence_timeout, long max_samples, double estimated_cores,
                                                   const teach::PipelineParams& params,
                                                   TickScheduling scheduling);
  ~LiveSession();

  std::uint32_t id() const { return id_; }
  const io::LoadedScene& scene() const { return scene_; }

  /// From the DDS thread: a validated pose (older sequence numbers are dropped).
  void OfferPose(const proto::PoseIn& pose, std::uint64_t writer_id);
  void CountRejectedPose() { ++stats_.poses_rejected; }
  /// Spin mode (any thread): the loop polls for a pose due shortly instead of sleeping on it,
  /// which saves the wake-up of a blocked thread (the largest part of the round trip) at the
  /// cost of the polling's CPU. The server allows it while it has a spare core per session.
  void SetSpin(bool spin) { spin_.store(spin, std::memory_order_relaxed); }
  /// From the request thread: starts recording into `stream` from the scene's initial state.
  void Start(storage::RecorderStream* stream);
  /// From the request thread: waits until a pose with a seq >= `seq` has come (at once for 0).
  /// @returns false after `timeout` s without one.
  bool WaitForPose(std::uint64_t seq, double timeout);
  /// From the request thread: stops the loop's recording (waits for the tick to end; at once
  /// when the recording is full). Afterwards the teaching session may be finished by the caller.
  void Stop();
  State state() const { return state_.load(); }
  /// The writer id of the client's pose writer (0 until a pose arrived).
  std::uint64_t writer_id() const { return writer_id_.load(); }
  /// Marks the demonstration interrupted (client lost: silence or liveliness lost); the loop
  /// stops recording. Any thread.
  void Interrupt();
  const teach::TeachingSession& teaching() const { return *teaching_; }
  storage::RecorderStream* stream() const { return stream_; }
  const LoopStats& stats() const { return stats_; }
  /// CPU seconds the loop thread has taken so far (any thread).
  double LoopCpuSeconds() const;
  double estimated_cores() const { return estimated_cores_; }
  /// How long after the last pose the loop declared the client silent (ms), or -1.
  double silence_detected_ms() const { return silence_detected_ms_.load(); }
  /// How far the recording's simulated time fell behind the wall clock (ms) when it ended:
  /// an overloaded server runs the fixed 1 ms step slower than real time, so the stored
  /// demonstration is slowed down against what the operator did.
  double behind_real_time_ms() const { return behind_ms_.load(); }

 private:
  LiveSession(std::uint32_t id, io::LoadedScene scene, Outputs outputs, double silence_timeout, double estimated_cores,
              TickScheduling scheduling);
  void ApplyScheduling();
  void Loop();
  /// Steps sample k and records it; @returns false when the trace was full (the sample is not
  /// recorded, here nor in the archive: the demonstration ends before it).
  bool Tick(std::int64_t k, const proto::PoseIn& pose);
  proto::PoseIn LatestPose(std::int64_t* age_ns);
  void TakeFreshPose();
  /// With pose_mu_ held: sleeps until shortly before the next pose is due, then polls for it.
  void SpinForPose(std::unique_lock<std::mutex>& lock, std::chrono::steady_clock::time_point latest);
  /// Waits for the next tick: a fresh pose at least kMinTickSpacing after the previous tick
  /// (when the loop is not ahead of the wall clock), or the previous tick + 1 ms.
  /// @returns when the tick was due (its pose's arrival or the clock's deadline).
  std::chrono::steady_clock::time_point WaitForTick(std::chrono::steady_clock::time_point previous, bool may_pull_in);

  const std::uint32_t id_;
  io::LoadedScene scene_;
  Outputs out_;
  const double silence_timeout_;
  const double estimated_cores_;
  const TickScheduling scheduling_;
  std::unique_ptr<teach::TeachingSession> teaching_;
  std::atomic<State> state_{State::kIdle};
  std::atomic<bool> quit_{false};
  storage::RecorderStream* stream_{nullptr};
  std::mutex pose_mu_;  // Held only to copy the latest pose.
  std::condition_variable pose_cv_;
  proto::PoseIn pose_;
  proto::PoseIn initial_;  // The scene's initial gripper as wire numbers.
  proto::PoseIn used_;     // Loop thread: the pose the last step used.
  bool have_pose_{false};
  bool fresh_pose_{false};  // A pose arrived since the last tick.
  std::int64_t pose_time_ns_{0};
  bool have_expected_{false};
  std::int64_t expected_ns_{0};  // Arrival time of the last pose on the stream's earliest phase.
  std::uint64_t expected_seq_{0};
  std::atomic<std::uint64_t> writer_id_{0};
  std::atomic<std::uint64_t> arrivals_{0};  // Poses taken, for polling without the lock.
  std::atomic<bool> spin_{false};
  LoopStats stats_;
  std::atomic<double> silence_detected_ms_{-1.0};
  std::chrono::steady_clock::time_point recording_started_;
  std::atomic<double> behind_ms_{0.0};
  msg::ForceFeedback force_msg_;
  msg::SceneFrame frame_msg_;
  storage::RecordedSample rec_;
  std::thread thread_;
  clockid_t loop_clock_{};  // the loop thread's CPU-time clock
  bool have_loop_clock_{false};
};

}  // namespace virep::server
