#include "client/teach/local_model.h"

#include <algorithm>
#include <cmath>

namespace virep::client {

void LocalForceModel::Update(const Eigen::Vector3d& w0, const Eigen::Vector3d& x0, double stiffness) {
  const bool usable = std::isfinite(stiffness) && stiffness >= 0.0;
  refused_ += !usable;
  w0_ = w0.allFinite() ? w0 : Eigen::Vector3d::Zero();
  x0_ = x0;
  k_ = usable ? stiffness : 0.0;
}

Eigen::Vector3d LocalForceModel::Render(const Eigen::Vector3d& x) const {
  const double f0 = w0_.norm();
  if (f0 <= 0.0 || k_ == 0.0 || !x.allFinite()) return w0_;
  const Eigen::Vector3d n = w0_ / f0;
  const double f = std::max(0.0, f0 - k_ * n.dot(x - x0_));  // Pressed further: more; let go: less, never a pull.
  return f * n;
}

Eigen::Vector3d WithLocalCorrection(const Eigen::Vector3d& f_safe, const LocalForceModel& model, const Eigen::Vector3d& x,
                                    double max_force) {
  const double w = model.w0().norm();
  if (w <= 0.0) return f_safe;
  const double share = std::min(1.0, f_safe.norm() / w);
  Eigen::Vector3d f = f_safe + share * (model.Render(x) - model.w0());
  if (f.norm() > max_force) f *= max_force / f.norm();
  return f;
}

}  // namespace virep::client
