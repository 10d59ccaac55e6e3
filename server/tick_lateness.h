// Tick lateness: how long after it was due each tick of a session's loop started. A tick is due
// when its pose has come (no earlier than the loop's minimum spacing) or when the server's clock
// says it must run without one, whichever is first; the time between that and its start is the
// wake-up and run-queue delay the operator feels as a late force. Counted in fixed bins so that
// the 1 kHz loop records it without allocating, and read by any thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

namespace virep::server {

/// Counts of ticks by lateness: bin i holds [i, i + 1) x kBinNs, the last bin everything later.
struct LatenessCounts {
  static constexpr int kBins = 401;
  static constexpr std::int64_t kBinNs = 25'000;  // 25 us: bins up to 10 ms
  std::array<std::uint64_t, kBins> n{};

  std::uint64_t Total() const;
  /// The upper edge (ms) of the bin holding the q-quantile (0 < q <= 1), so never below the true
  /// value; +infinity when it falls in the last bin; 0 without counts.
  double QuantileMs(double q) const;
  LatenessCounts& operator+=(const LatenessCounts& o);
  /// The counts added since `earlier` (a snapshot of the same histogram).
  LatenessCounts operator-(const LatenessCounts& earlier) const;
};

/// When a tick waiting for its pose was due: when the pose came (`fresh`, at `arrived`), but not
/// before the loop's minimum spacing (`earliest`) nor after its deadline (`latest`); at the
/// deadline without a pose, or when the loop may not pull a tick in.
template <typename TimePoint>
TimePoint WaitedTickDue(bool may_pull_in, bool fresh, TimePoint arrived, TimePoint earliest, TimePoint latest) {
  if (!may_pull_in || !fresh) return latest;
  return arrived < earliest ? earliest : (latest < arrived ? latest : arrived);
}

/// When the tick numbered `ticks` (0-based) of a loop started at `started` with period `period`
/// was owed: at the end of its slot, once the wall clock had passed it (a loop behind).
template <typename TimePoint, typename Duration>
TimePoint OwedTickDue(TimePoint started, std::int64_t ticks, Duration period) {
  return started + (ticks + 1) * period;
}

/// Ticks later than this at p99 make the operator feel late forces (the capacity target).
inline constexpr double kLateTickP99Ms = 1.0;

/// What to say when `late`'s p99 is beyond kLateTickP99Ms ("" when it is not): how late, and
/// what helps, which depends on whether the loops already run real-time.
std::string LatenessWarning(const LatenessCounts& late, bool realtime);

class LatenessHistogram {
 public:
  /// From the loop thread only (one writer; readers see each bin's count atomically).
  void Add(std::int64_t late_ns);
  LatenessCounts Snapshot() const;

 private:
  std::array<std::atomic<std::uint64_t>, LatenessCounts::kBins> bins_{};
};

}  // namespace virep::server
