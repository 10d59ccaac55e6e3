#include "server/live_session.h"

#include <pthread.h>

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "server/admission.h"
#include "server/scheduling.h"

namespace virep::server {

namespace {
using Clock = std::chrono::steady_clock;
constexpr std::chrono::nanoseconds kTick{1'000'000};  // 1 kHz
constexpr double kDt = 1e-3;                           // s, the fixed step
constexpr int kFrameEvery = 16;                        // ticks per scene frame (~60 Hz)
// A fresh pose starts the tick at once if the previous tick is at least this old, so the
// tick's phase locks onto the station's stream (least latency); the next tick is due 1 ms
// after this one at the latest (the server clock when no pose comes).
constexpr std::chrono::nanoseconds kMinTickSpacing{250'000};
// Pulled-in ticks may run ahead of the wall clock by at most this many ticks (a flood of poses
// cannot speed the simulation up).
constexpr std::int64_t kMaxTicksAhead = 5;
// While poses stream, a tick waits this much past 1 ms for the next one before it holds the
// last pose: arrival jitter must not let the clock fire just before each pose.
constexpr std::chrono::nanoseconds kStreamGrace{500'000};
constexpr std::int64_t kStreamingAgeNs = 5'000'000;  // A pose younger than this: streaming.
// A loop more than one tick behind the wall clock ticks at once (holding the latest pose) until
// it has caught up, so the recording's time stays the operator's; a stall longer than this many
// ticks is not made up in a burst: the clock is rebased and the loss shows as time behind.
constexpr std::int64_t kMaxCatchUpTicks = 100;
// The next pose is expected on the earliest phase of the stream seen lately: a pose that came
// late (the station's thread woke late) does not shift the expectation, an early one does at
// once; the expectation drifts later by this much per pose so that it follows a stream whose
// phase moves later.
constexpr std::int64_t kPhaseDriftNs = 2'000;
constexpr std::int64_t kMaxExtrapolatedPoses = 100;  // Beyond (lost poses, a restart): start over.
// A spinning loop sleeps until this long before the next pose is due (a sleeping thread wakes
// tens of microseconds late on a VM), then polls for it until this long after: the wake-up of
// a thread blocked on the pose is the largest part of the round trip otherwise.
constexpr std::chrono::nanoseconds kSpinLead{120'000};
constexpr std::chrono::nanoseconds kSpinTail{150'000};

// The trace of a live demonstration of at most `max_samples` samples: raw runs and their
// contacts scaled as the ten-minute default (20,000 runs and 8 contacts each per 600,000
// samples), never fewer than 1,000 runs.
teach::SessionOptions LiveOptions(long max_samples, const teach::PipelineParams& params) {
  teach::SessionOptions o;
  o.params = params;
  o.limits.max_samples = max_samples;
  o.limits.max_runs = std::min(max_samples, std::max(1000L, max_samples / 30));
  o.limits.max_run_contacts = 8 * o.limits.max_runs;
  return o;
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

void CopyPose(const geometry::Pose& X, double* out) {
  const auto q = geometry::QuaternionWxyz(X);
  for (int i = 0; i < 3; ++i) out[i] = X.translation()[i];
  for (int i = 0; i < 4; ++i) out[3 + i] = q[i];
}
}  // namespace

Result<std::unique_ptr<LiveSession>> LiveSession::Open(std::uint32_t id, io::LoadedScene scene, Outputs outputs,
                                                       double silence_timeout, long max_samples, double estimated_cores,
                                                       const teach::PipelineParams& params,
                                                       TickScheduling scheduling) {
  std::unique_ptr<LiveSession> s(
      new LiveSession(id, std::move(scene), outputs, silence_timeout, estimated_cores, scheduling));
  auto teaching = teach::TeachingSession::Create(s->scene_.scene, s->scene_.sha256, LiveOptions(max_samples, params));
  if (!teaching.ok()) return teaching.status();
  s->teaching_ = *std::move(teaching);
  s->thread_ = std::thread([p = s.get()] { p->Loop(); });
  // Named for top -H, perf and gdb ("virep-tick-12"; at most 15 characters).
  const std::string name = "virep-tick-" + std::to_string(id % 10000);
  pthread_setname_np(s->thread_.native_handle(), name.c_str());
  s->have_loop_clock_ = pthread_getcpuclockid(s->thread_.native_handle(), &s->loop_clock_) == 0;
  return s;
}

LiveSession::LiveSession(std::uint32_t id, io::LoadedScene scene, Outputs outputs, double silence_timeout,
                         double estimated_cores, TickScheduling scheduling)
    : id_(id), scene_(std::move(scene)), out_(outputs), silence_timeout_(silence_timeout),
      estimated_cores_(estimated_cores), scheduling_(scheduling) {
  const geometry::Pose& X = scene_.scene.dlo().initial_gripper;
  pose_.session = id;
  pose_.X_WD = X;
  pose_.p = {X.translation().x(), X.translation().y(), X.translation().z()};
  pose_.wxyz = geometry::QuaternionWxyz(X);
  // The recorded pose is rebuilt from these numbers on replay: make the held initial pose the
  // same rebuilt one.
  pose_.X_WD = geometry::PoseFromPositionQuaternion({pose_.p[0], pose_.p[1], pose_.p[2]}, pose_.wxyz).value();
  initial_ = used_ = pose_;
  frame_msg_.nodes().reserve(3 * 1001);
  frame_msg_.contacts().reserve(64);
}

LiveSession::~LiveSession() {
  quit_ = true;
  pose_cv_.notify_one();
  if (thread_.joinable()) thread_.join();
}

void LiveSession::OfferPose(const proto::PoseIn& pose, std::uint64_t writer_id) {
  {
    std::lock_guard<std::mutex> lock(pose_mu_);
    if (have_pose_ && pose.seq <= pose_.seq) {
      ++stats_.poses_out_of_order;
      return;
    }
    pose_ = pose;
    have_pose_ = true;
    fresh_pose_ = true;
    pose_time_ns_ = NowNs();
    writer_id_ = writer_id;
    const std::int64_t poses = have_expected_ ? static_cast<std::int64_t>(pose.seq - expected_seq_) : 0;
    const std::int64_t extrapolated = expected_ns_ + poses * (kTick.count() + kPhaseDriftNs);
    expected_ns_ = have_expected_ && poses <= kMaxExtrapolatedPoses ? std::min(pose_time_ns_, extrapolated) : pose_time_ns_;
    expected_seq_ = pose.seq;
    have_expected_ = true;
    arrivals_.fetch_add(1, std::memory_order_release);
  }
  pose_cv_.notify_all();  // The loop, and a start request waiting for this pose.
}

Clock::time_point LiveSession::WaitForTick(Clock::time_point previous, bool may_pull_in) {
  std::unique_lock<std::mutex> lock(pose_mu_);
  const bool streaming = have_pose_ && NowNs() - pose_time_ns_ < kStreamingAgeNs;
  const Clock::time_point earliest = previous + kMinTickSpacing;
  const Clock::time_point latest = previous + kTick + (streaming && may_pull_in ? kStreamGrace : std::chrono::nanoseconds(0));
  if (may_pull_in && streaming && spin_.load(std::memory_order_relaxed)) SpinForPose(lock, latest);
  if (may_pull_in) pose_cv_.wait_until(lock, latest, [&] { return fresh_pose_ || quit_.load(); });
  // Due when its pose came (not before the spacing), at the clock's deadline without one.
  const Clock::time_point arrived{std::chrono::nanoseconds(pose_time_ns_)};
  const Clock::time_point due = WaitedTickDue(may_pull_in, fresh_pose_, arrived, earliest, latest);
  fresh_pose_ = false;
  lock.unlock();
  std::this_thread::sleep_until(may_pull_in ? earliest : latest);
  return due;
}

void LiveSession::SpinForPose(std::unique_lock<std::mutex>& lock, Clock::time_point latest) {
  Clock::time_point due{std::chrono::nanoseconds(expected_ns_) + kTick};
  // Poses lost since: the next one is due on the same phase (a few ticks at most: streaming).
  for (const auto now = Clock::now(); due + kSpinTail < now;) due += kTick;
  pose_cv_.wait_until(lock, std::min(due - kSpinLead, latest), [&] { return fresh_pose_ || quit_.load(); });
  const Clock::time_point until = std::min(due + kSpinTail, latest);
  if (fresh_pose_ || quit_.load() || Clock::now() >= until) return;
  const std::uint64_t seen = arrivals_.load(std::memory_order_relaxed);
  ++stats_.spins;
  lock.unlock();
  while (arrivals_.load(std::memory_order_acquire) == seen && !quit_.load(std::memory_order_relaxed) &&
         Clock::now() < until) {
    std::this_thread::yield();  // Lets a DDS thread bringing the pose run on this core.
  }
  lock.lock();
}

void LiveSession::TakeFreshPose() {
  std::lock_guard<std::mutex> lock(pose_mu_);
  fresh_pose_ = false;
}

proto::PoseIn LiveSession::LatestPose(std::int64_t* age_ns) {
  std::lock_guard<std::mutex> lock(pose_mu_);
  *age_ns = have_pose_ ? NowNs() - pose_time_ns_ : 0;
  return pose_;
}

double LiveSession::LoopCpuSeconds() const { return have_loop_clock_ ? CpuClockSeconds(loop_clock_) : 0.0; }

bool LiveSession::WaitForPose(std::uint64_t seq, double timeout) {
  std::unique_lock<std::mutex> lock(pose_mu_);
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
  return pose_cv_.wait_until(lock, until, [&] { return seq == 0 || (have_pose_ && pose_.seq >= seq); });
}

void LiveSession::Start(storage::RecorderStream* stream) {
  stream_ = stream;
  state_ = State::kStarting;
  while (state_.load() == State::kStarting) std::this_thread::sleep_for(std::chrono::microseconds(200));
}

void LiveSession::Stop() {
  State expected = State::kRecording;
  if (!state_.compare_exchange_strong(expected, State::kStopping)) return;  // Interrupted or full: over.
  while (state_.load() == State::kStopping) std::this_thread::sleep_for(std::chrono::microseconds(200));
}

void LiveSession::Interrupt() {
  std::int64_t age = 0;
  LatestPose(&age);
  State expected = State::kRecording;
  if (state_.compare_exchange_strong(expected, State::kInterrupted)) silence_detected_ms_ = static_cast<double>(age) * 1e-6;
}

bool LiveSession::Tick(std::int64_t k, const proto::PoseIn& pose) {
  const double t = static_cast<double>(k) * kDt;
  teach::TeachOutput out = teaching_->Step(teach::TeachInput{t, pose.X_WD, pose.grip});
  const dlo::DloState& dlo = teaching_->dlo_state();
  // Local stiffness for client-side rendering over slow links: what the hand meets through the
  // cable along the direction in which the contacts push (the kinematic RLO, which has no
  // contact forces: the coupling's along the force), nothing when it lets go.
  Eigen::Vector3d axis = dlo::ContactPushDirection(dlo);
  const double stiffness = pose.grip ? dlo::HeldStiffness(teaching_->model(), dlo, axis) : 0.0;
  if (stiffness == 0.0) axis.setZero();
  out.dlo.input_rejected = out.dlo.input_rejected || out.input != teach::PoseVerdict::kOk;
  proto::ForceToWire(id_, pose, k, out.dlo, stiffness, axis, true, &force_msg_);
  out_.force->Write(force_msg_);
  // The recording holds the pose the step used (the held or caught-up one when the gate
  // refused the device's), so that replaying it takes the very same steps.
  if (out.input == teach::PoseVerdict::kOk) used_ = pose;
  if (out.caught_up) {
    for (int i = 0; i < 3; ++i) used_.p[i] = out.X_WD_used.translation()[i];
    used_.wxyz = out.used_wxyz;
    used_.X_WD = out.X_WD_used;
  }
  rec_.seq = k;
  rec_.t = t;
  for (int i = 0; i < 3; ++i) rec_.device[i] = used_.p[i];
  for (int i = 0; i < 4; ++i) rec_.device[3 + i] = used_.wxyz[i];
  CopyPose(dlo.X_WG, rec_.proxy);
  for (int i = 0; i < 3; ++i) {
    rec_.wrench[i] = out.dlo.clamp.force[i];
    rec_.wrench[3 + i] = out.dlo.clamp.torque[i];
  }
  rec_.buttons = pose.grip ? 1u : 0u;
  contact::FormatState(*out.state, rec_.state, sizeof(rec_.state));
  if (k % kFrameEvery == 0) {
    proto::FrameToWire(id_, k, t, dlo, *out.state, pose.X_WD, out.dlo.device.force, true, &frame_msg_);
    out_.frame->Write(frame_msg_);
  }
  if (out.overflow) return false;
  if (!stream_->Push(rec_)) ++stats_.recorder_dropped;
  return true;
}

void LiveSession::ApplyScheduling() {
  // Real-time: the tick preempts every normal thread (checked at the server's start, so a
  // refusal here is the kernel's change of mind: said, and the slice taken instead).
  if (scheduling_.priority > 0) {
    const Status rt = RequestRealtime(scheduling_.priority);
    if (rt.ok()) return;
    spdlog::warn("session {}: its tick thread is not real-time ({}); it asks for the scheduler slice instead", id_, rt.message());
  }
  // Sooner after its wake-up behind the other sessions' ticks and the DDS threads (scheduling.h).
  if (const Status slice = scheduling_.slice.count() > 0 ? RequestSlice(scheduling_.slice) : Status::Ok(); !slice.ok()) {
    spdlog::warn("session {}: its tick thread runs on the default scheduler slice ({})", id_, slice.message());
  }
}

void LiveSession::Loop() {
  ApplyScheduling();
  auto previous = Clock::now();
  auto started = previous;
  std::uint64_t ticks = 0;
  std::int64_t k = 0, idle = 0;
  const auto silence = std::chrono::duration<double>(silence_timeout_);
  const std::int64_t silence_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(silence).count();
  while (!quit_.load()) {
    const std::int64_t wall_ticks = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - started) / kTick;
    const std::int64_t lead = static_cast<std::int64_t>(ticks) - wall_ticks;
    Clock::time_point due = OwedTickDue(started, static_cast<std::int64_t>(ticks), kTick);  // when behind
    if (lead < -kMaxCatchUpTicks) {
      started += (-lead) * kTick;  // Not made up: see kMaxCatchUpTicks.
      ++stats_.stalls;
    }
    if (lead < 0) {
      TakeFreshPose();  // Behind: tick at once.
    } else {
      due = WaitForTick(previous, lead < kMaxTicksAhead);
    }
    ++ticks;
    const Clock::time_point now = Clock::now();
    stats_.lateness.Add(std::chrono::duration_cast<std::chrono::nanoseconds>(now - due).count());
    if (now - previous > 2 * kTick) ++stats_.late_ticks;
    previous = now;
    std::int64_t age = 0;
    const proto::PoseIn pose = LatestPose(&age);
    State s = state_.load();
    if (s == State::kStarting) {
      silence_detected_ms_ = -1.0;
      behind_ms_ = 0.0;
      recording_started_ = now;
      teaching_->Reset();
      used_ = initial_;
      k = 0;
      state_ = s = State::kRecording;
    }
    if (s == State::kRecording) {
      if (age > silence_ns) {
        Interrupt();  // The client went silent: samples so far are kept.
      } else if (teaching_->trace().size() >= teaching_->trace().limits().max_samples || !Tick(k, pose)) {
        State expected = State::kRecording;
        state_.compare_exchange_strong(expected, State::kFull);  // Ends at sample k - 1.
      } else {
        ++k;
      }
      // Sample k-1 stands for wall time (k-1) ms after the start.
      behind_ms_ = std::chrono::duration<double, std::milli>(now - recording_started_).count() - static_cast<double>(k - 1);
    } else if (s == State::kStopping) {
      state_ = State::kIdle;  // Acknowledged: the loop no longer touches the teaching session.
    } else if (++idle % kFrameEvery == 0) {
      proto::FrameToWire(id_, -1, 0.0, teaching_->dlo_state(), contact::ContactState{}, pose.X_WD,
                         Eigen::Vector3d::Zero(), false, &frame_msg_);
      out_.frame->Write(frame_msg_);
    }
    ++stats_.ticks;
  }
}

}  // namespace virep::server
