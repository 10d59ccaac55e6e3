#include "client/teach/passivity.h"

#include <algorithm>

namespace virep::client {

namespace {
// Below this speed (m/s) damping cannot remove energy (a device at rest neither gains nor loses
// any); the deficit, if any, is carried to the next period.
constexpr double kMinSpeed = 1e-6;
}  // namespace

Eigen::Vector3d PassivityController::Apply(const Eigen::Vector3d& f, const Eigen::Vector3d& v, double T) {
  const double e = energy_ + T * (-f.dot(v));
  const double v2 = v.squaredNorm();
  if (e >= 0.0 || v2 < kMinSpeed * kMinSpeed) {
    energy_ = e;
    return f;
  }
  // alpha = -E / (T |v|^2): the damping force -alpha v absorbs exactly the deficit this period.
  const double alpha = -e / (T * v2);
  ++active_;
  max_alpha_ = std::max(max_alpha_, alpha);
  energy_ = 0.0;
  return f - alpha * v;
}

}  // namespace virep::client
