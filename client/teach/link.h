// A simulated slow link for tests and demonstrations (`virep-teach --inject-*`): delays each
// message by a fixed delay plus uniform jitter and drops a share of them; messages come out in
// order of release time (a late one can overtake nothing: the newest released wins, as a
// keep-last-1 reader would see). Pure logic: the caller gives the time; seeded, deterministic.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <optional>
#include <random>

#include <Eigen/Core>

namespace virep::client {

struct LinkImpairment {
  double delay{0.0};   ///< s
  double jitter{0.0};  ///< s, uniform in [0, jitter]
  double loss{0.0};    ///< probability a message is dropped
  bool active() const { return delay > 0 || jitter > 0 || loss > 0; }
};

/// Carries messages of type T (a force, a pose, a force update with its context).
template <typename T>
class ImpairedLinkOf {
 public:
  explicit ImpairedLinkOf(LinkImpairment impairment, std::uint32_t seed = 1) : impairment_(impairment), rng_(seed) {}
  /// A message sent at time t (s).
  void Send(double t, const T& value) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(rng_) < impairment_.loss) return;
    const double release = t + impairment_.delay + impairment_.jitter * u(rng_);
    const auto at = std::upper_bound(queue_.begin(), queue_.end(), release,
                                     [](double r, const Pending& p) { return r < p.release; });
    queue_.insert(at, Pending{release, value});
  }
  /// The newest message released by time t, if one was released since the last call.
  std::optional<T> Receive(double t) {
    std::optional<T> newest;
    while (!queue_.empty() && queue_.front().release <= t) {
      newest = queue_.front().value;
      queue_.pop_front();
    }
    return newest;
  }

 private:
  struct Pending {
    double release;
    T value;
  };
  LinkImpairment impairment_;
  std::mt19937 rng_;
  std::deque<Pending> queue_;  // sorted by release time
};

using ImpairedLink = ImpairedLinkOf<Eigen::Vector3d>;

}  // namespace virep::client
