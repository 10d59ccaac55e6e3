#include "server/tick_lateness.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace virep::server {

std::uint64_t LatenessCounts::Total() const {
  std::uint64_t total = 0;
  for (std::uint64_t c : n) total += c;
  return total;
}

double LatenessCounts::QuantileMs(double q) const {
  const std::uint64_t total = Total();
  if (total == 0) return 0.0;
  // The rank of the q-quantile among `total` ordered ticks (1-based, at least the first).
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total))));
  std::uint64_t seen = 0;
  for (int i = 0; i < kBins; ++i) {
    seen += n[i];
    if (seen >= rank) {
      return i == kBins - 1 ? std::numeric_limits<double>::infinity() : static_cast<double>((i + 1) * kBinNs) * 1e-6;
    }
  }
  return std::numeric_limits<double>::infinity();
}

LatenessCounts& LatenessCounts::operator+=(const LatenessCounts& o) {
  for (int i = 0; i < kBins; ++i) n[i] += o.n[i];
  return *this;
}

LatenessCounts LatenessCounts::operator-(const LatenessCounts& earlier) const {
  LatenessCounts d;
  for (int i = 0; i < kBins; ++i) d.n[i] = n[i] - std::min(n[i], earlier.n[i]);
  return d;
}

std::string LatenessWarning(const LatenessCounts& late, bool realtime) {
  const double p99 = late.QuantileMs(0.99);
  if (!(p99 > kLateTickP99Ms)) return "";
  char head[160];
  if (std::isinf(p99)) {
    std::snprintf(head, sizeof head, "had 1 %% of its ticks late by more than %.0f ms", static_cast<double>((LatenessCounts::kBins - 1) * LatenessCounts::kBinNs) * 1e-6);
  } else {
    std::snprintf(head, sizeof head, "had its ticks late by up to %.3f ms at p99 (the target: under %.0f ms)", p99, kLateTickP99Ms);
  }
  return std::string(head) + ": the operator felt late forces; " +
         (realtime ? "the loops run real-time, so the cores are over-full: fewer sessions or a lower --cpu-budget"
                   : "on a machine whose cores other work shares, --tick-priority runs the loops real-time");
}

void LatenessHistogram::Add(std::int64_t late_ns) {
  const std::int64_t bin = std::clamp<std::int64_t>(late_ns / LatenessCounts::kBinNs, 0, LatenessCounts::kBins - 1);
  // One writer: a load and a store, no read-modify-write on the 1 kHz path.
  std::atomic<std::uint64_t>& b = bins_[static_cast<std::size_t>(bin)];
  b.store(b.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

LatenessCounts LatenessHistogram::Snapshot() const {
  LatenessCounts c;
  for (int i = 0; i < LatenessCounts::kBins; ++i) c.n[i] = bins_[i].load(std::memory_order_relaxed);
  return c;
}

}  // namespace virep::server
