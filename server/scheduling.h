// The tick threads' request to the kernel's scheduler. A session's tick is short (tens of
// microseconds) and due every millisecond; with many sessions and the DDS threads on few cores
// the default slice lets a woken tick wait behind a longer-running thread. Linux 6.12 and
// later (EEVDF) take a custom slice for a normal thread (sched_attr.sched_runtime, 0.1-100 ms,
// no privilege needed): a thread asking for a short one gets an earlier deadline, so it runs
// sooner after its wake-up and for less before it yields. Older kernels accept the request
// and ignore it. A dedicated server may instead run its tick threads real-time (SCHED_FIFO):
// they then preempt every normal thread at once; that needs privilege (CAP_SYS_NICE, or an
// rtprio limit: LimitRTPRIO in a systemd unit) and a CPU budget, which keeps the loops from
// taking the cores the DDS and request threads need.
#pragma once

#include <chrono>

#include "common/base/status.h"

namespace virep::server {

/// The slices the kernel grants a normal thread (it clamps a request into this range).
inline constexpr std::chrono::microseconds kMinSlice{100}, kMaxSlice{100'000};
/// The slice a tick thread asks for by default: the shortest the kernel grants.
inline constexpr std::chrono::microseconds kTickSlice = kMinSlice;

/// Asks for `slice` on the calling thread, keeping its normal policy and nice value.
/// @returns the kernel's refusal, if any.
Status RequestSlice(std::chrono::microseconds slice);

/// Real-time priorities a tick thread may take (SCHED_FIFO; 0 means a normal thread).
inline constexpr int kMinTickPriority = 1, kMaxTickPriority = 98;

/// Makes the calling thread SCHED_FIFO at `priority`. @returns the kernel's refusal (with what
/// grants it), if any.
Status RequestRealtime(int priority);

/// Whether a thread of this process may become SCHED_FIFO at `priority` (tried on a thread of its
/// own). @returns the refusal, saying what grants it.
Status CheckRealtimeAllowed(int priority);

/// The calling thread's policy (SCHED_OTHER, SCHED_FIFO, ...) and real-time priority.
struct ThreadPolicy {
  int policy{0};
  int priority{0};
};
ThreadPolicy CurrentPolicy();

/// Whether the running kernel keeps a normal thread's own slice (Linux 6.12 and later).
bool KernelTakesCustomSlices();

/// The slice the kernel keeps for the calling thread (its default one unless one was asked
/// for; 0 on kernels before 6.12).
Result<std::chrono::microseconds> CurrentSlice();

}  // namespace virep::server
