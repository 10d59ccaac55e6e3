#include "client/teach/link.h"

#include <algorithm>

namespace virep::client {

ImpairedLink::ImpairedLink(LinkImpairment impairment, std::uint32_t seed) : impairment_(impairment), rng_(seed) {}

void ImpairedLink::Send(double t, const Eigen::Vector3d& value) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng_) < impairment_.loss) return;
  const double release = t + impairment_.delay + impairment_.jitter * u(rng_);
  const auto at = std::upper_bound(queue_.begin(), queue_.end(), release,
                                   [](double r, const Pending& p) { return r < p.release; });
  queue_.insert(at, Pending{release, value});
}

std::optional<Eigen::Vector3d> ImpairedLink::Receive(double t) {
  std::optional<Eigen::Vector3d> newest;
  while (!queue_.empty() && queue_.front().release <= t) {
    newest = queue_.front().value;
    queue_.pop_front();
  }
  return newest;
}

}  // namespace virep::client
