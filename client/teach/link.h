// A simulated slow link for tests and demonstrations (`virep-teach --inject-*`): delays each
// message by a fixed delay plus uniform jitter and drops a share of them; messages come out in
// order of release time (a late one can overtake nothing: the newest released wins, as a
// keep-last-1 reader would see). Pure logic: the caller gives the time; seeded, deterministic.
#pragma once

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

class ImpairedLink {
 public:
  explicit ImpairedLink(LinkImpairment impairment, std::uint32_t seed = 1);
  /// A message sent at time t (s).
  void Send(double t, const Eigen::Vector3d& value);
  /// The newest message released by time t, if one was released since the last call.
  std::optional<Eigen::Vector3d> Receive(double t);

 private:
  struct Pending {
    double release;
    Eigen::Vector3d value;
  };
  LinkImpairment impairment_;
  std::mt19937 rng_;
  std::deque<Pending> queue_;  // sorted by release time
};

}  // namespace virep::client
