// virep-server: teaching sessions over DDS. Request/reply opens and closes sessions and starts,
// stops and aborts demonstrations; poses are dispatched to the sessions' haptic loops; a
// stopped demonstration is finished (runs, transitions, program) and stored with its samples.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "proto/dds/bus.h"
#include "proto/gen/Virep.h"
#include "server/live_session.h"
#include "server/tick_lateness.h"
#include "server/scheduling.h"
#include "storage/recorder.h"
#include "storage/store.h"

namespace virep::server {

struct ServerOptions {
  std::string db;                 ///< SQLite archive file.
  proto::BusOptions bus;
  double silence_timeout{0.09};   ///< s without a pose before a recording is interrupted.
  int max_sessions{32};
  /// Up to this many sessions the loops poll for their poses (LiveSession::SetSpin): a
  /// shorter round trip where a thread's wake-up is slow, a part of a core each. More sessions
  /// sleep on their poses. -1: the cores beyond the first (1 on a 2-core machine); 0: never,
  /// the default (decisions.md: on this machine class sleeping is as fast at p50, steadier,
  /// and takes a fifth of the CPU).
  int spin_sessions{0};
  /// Longest demonstration (s of samples at 1 kHz): a session's trace holds this many (65 B a
  /// sample, 113 B with an elastic cable); a full one ends the demonstration there, analysed.
  double max_demo_seconds{600.0};
  /// Cores the sessions' haptic loops may take together, each estimated from its scene when it
  /// opens (server/admission.h); a session beyond it is refused. -1: half the machine's cores;
  /// 0: no limit.
  double cpu_budget{-1.0};
  /// Scheduler slice (us) each session's loop thread asks for (scheduling.h): short, so that a
  /// tick woken behind other threads runs soon (Linux >= 6.12). 0: the kernel's default.
  int tick_slice_us{static_cast<int>(kTickSlice.count())};
  /// SCHED_FIFO priority of each session's loop thread (scheduling.h; 0: a normal thread on
  /// --tick-slice). Refused at start when the kernel does not grant it or without a CPU budget.
  int tick_priority{0};
};

class Server {
 public:
  VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(Server)
  static Result<std::unique_ptr<Server>> Start(const ServerOptions& options);
  ~Server();
  /// Serves requests until `stop` becomes true.
  void Run(const std::atomic<bool>& stop);
  /// The tick lateness counts of every open session's loop since it opened (any thread).
  LatenessCounts TickLateness();

 private:
  struct Recording {
    std::int64_t demo{0};
    std::string client;
    double loop_cpu0{0};  // s, the loop thread's CPU time when it started
    std::chrono::steady_clock::time_point started;
    LatenessCounts lateness0;  // the loop's tick lateness counts when it started
  };
  explicit Server(const ServerOptions& options);
  void OnPoses();
  /// With sessions_mu_ held: spin mode for every session while they are few enough.
  void UpdateSpinLocked();
  void LogBudget() const;
  /// Says when a demonstration's ticks were late beyond the capacity target at p99.
  void WarnIfLate(std::uint32_t session, std::int64_t demo, const LatenessCounts& late) const;
  void HandleRequests();
  msg::SessionReply Handle(const msg::SessionRequest& req);
  msg::SessionReply Open(const msg::SessionRequest& req);
  msg::SessionReply StartDemo(const msg::SessionRequest& req, LiveSession* s);
  msg::SessionReply StopDemo(const msg::SessionRequest& req, LiveSession* s, bool abort);
  /// Ends the recording of `s` with `status`; returns the demonstration id.
  std::int64_t EndRecording(LiveSession* s, storage::DemoStatus status);
  /// Finishes the stopped demonstration `demo` of `s` and stores its runs and program into r.
  msg::SessionReply AnalyseAndStore(LiveSession* s, std::int64_t demo, msg::SessionReply r);
  void Housekeeping();
  void MeasureCpu();
  void HandleArchiveRequests();
  msg::ArchiveReply RunArchive(const msg::ArchiveRequest& req);

  ServerOptions options_;
  // Other virep-server participants on the domain (set from DDS threads until bus_ is gone:
  // declared before it, destroyed after it).
  std::atomic<int> other_servers_{0};
  std::atomic<bool> serving_{false};
  std::unique_ptr<storage::Store> store_;  // the request thread's connection
  std::unique_ptr<storage::Recorder> recorder_;
  std::unique_ptr<proto::Bus> bus_;
  std::unique_ptr<proto::Reader<msg::SessionRequest>> requests_;
  std::unique_ptr<proto::Writer<msg::SessionReply>> replies_;
  std::unique_ptr<proto::Reader<msg::HapticPose>> poses_;
  std::unique_ptr<proto::Writer<msg::ForceFeedback>> force_;
  std::unique_ptr<proto::Writer<msg::SceneFrame>> frames_;
  std::unique_ptr<proto::Reader<msg::ArchiveRequest>> archive_requests_;
  std::unique_ptr<proto::Writer<msg::ArchiveReply>> archive_replies_;
  std::mutex sessions_mu_;  // the map (the DDS thread looks sessions up)
  std::map<std::uint32_t, std::unique_ptr<LiveSession>> sessions_;
  std::map<std::uint32_t, Recording> recordings_;  // request thread only
  double budget_cores_{0};                         // 0: no limit
  // The process's CPU over the last second (Housekeeping; request thread only).
  double measured_cores_{0};
  double cpu_mark_{-1};
  bool over_budget_{false};  // the last measurement was above the budget (logged once)
  std::chrono::steady_clock::time_point cpu_mark_time_;
  std::uint32_t next_id_{1};
  std::atomic<std::uint64_t> unknown_session_poses_{0};
  std::mutex wake_mu_;
  std::condition_variable wake_;
  bool pending_{false};
};

}  // namespace virep::server
