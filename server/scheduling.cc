#include "server/scheduling.h"

#include <pthread.h>
#include <sched.h>
#include <sys/syscall.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <string>
#include <thread>

namespace virep::server {

namespace {
// The kernel's struct sched_attr (include/uapi/linux/sched/types.h; glibc 2.36 has no wrapper).
struct SchedAttr {
  std::uint32_t size;
  std::uint32_t policy;
  std::uint64_t flags;
  std::int32_t nice;
  std::uint32_t priority;
  std::uint64_t runtime;  // ns: the slice of a SCHED_OTHER thread (Linux >= 6.12)
  std::uint64_t deadline;
  std::uint64_t period;
};

Status Errno(const std::string& what) { return Status::Internal(what + ": " + std::strerror(errno)); }
}  // namespace

Status RequestSlice(std::chrono::microseconds slice) {
  SchedAttr a{};
  if (syscall(SYS_sched_getattr, 0, &a, sizeof(a), 0) != 0) return Errno("sched_getattr");
  if (a.policy != SCHED_OTHER) return Status::Ok();  // A real-time thread keeps its policy.
  a.size = sizeof(a);
  a.runtime = static_cast<std::uint64_t>(std::chrono::nanoseconds(slice).count());
  if (syscall(SYS_sched_setattr, 0, &a, 0) != 0) return Errno("sched_setattr");
  return Status::Ok();
}

Status RequestRealtime(int priority) {
  if (priority < kMinTickPriority || priority > kMaxTickPriority) {
    return Status::InvalidArgument("a tick thread's real-time priority must be in [" + std::to_string(kMinTickPriority) +
                                   ", " + std::to_string(kMaxTickPriority) + "]");
  }
  sched_param p{};
  p.sched_priority = priority;
  if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p); e != 0) {
    return Status::Unavailable("the kernel refuses SCHED_FIFO priority " + std::to_string(priority) + " (" +
                               std::strerror(e) + "): it needs CAP_SYS_NICE or an rtprio limit of at least " +
                               std::to_string(priority) + " (ulimit -r; LimitRTPRIO= in a systemd unit)");
  }
  return Status::Ok();
}

Status CheckRealtimeAllowed(int priority) {
  Status result;
  std::thread([&] { result = RequestRealtime(priority); }).join();
  return result;
}

ThreadPolicy CurrentPolicy() {
  int policy = 0;
  sched_param p{};
  if (pthread_getschedparam(pthread_self(), &policy, &p) != 0) return {};
  return {policy, p.sched_priority};
}

bool KernelTakesCustomSlices() {
  utsname u{};
  int major = 0, minor = 0;
  if (uname(&u) != 0 || std::sscanf(u.release, "%d.%d", &major, &minor) != 2) return false;
  return major > 6 || (major == 6 && minor >= 12);
}

Result<std::chrono::microseconds> CurrentSlice() {
  SchedAttr a{};
  if (syscall(SYS_sched_getattr, 0, &a, sizeof(a), 0) != 0) return Errno("sched_getattr");
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::nanoseconds(a.runtime));
}

}  // namespace virep::server
