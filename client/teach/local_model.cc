#include "client/teach/local_model.h"

#include <algorithm>
#include <cmath>

namespace virep::client {

void LocalForceModel::Update(const Eigen::Vector3d& w0, const Eigen::Vector3d& x0, double stiffness,
                             const Eigen::Vector3d& axis) {
  const bool usable = std::isfinite(stiffness) && stiffness >= 0.0;
  refused_ += !usable;
  // A force or anchor that is not finite leaves nothing to render, not even the local spring.
  const bool force = w0.allFinite() && x0.allFinite();
  w0_ = force ? w0 : Eigen::Vector3d::Zero();
  x0_ = force ? x0 : Eigen::Vector3d::Zero();
  k_ = usable && force ? stiffness : 0.0;
  const bool unit = axis.allFinite() && std::abs(axis.norm() - 1.0) < 1e-6;
  const bool no_axis = axis.allFinite() && axis.isZero(0.0);
  refused_axis_ += !unit && !no_axis;
  axis_ = unit ? axis : Eigen::Vector3d::Zero();
}

Eigen::Vector3d LocalForceModel::Render(const Eigen::Vector3d& x) const {
  const double f0 = w0_.norm();
  const bool along_force = axis_.isZero(0.0);
  if (k_ == 0.0 || !x.allFinite() || (along_force && f0 <= 0.0)) return w0_;
  const Eigen::Vector3d n = along_force ? Eigen::Vector3d(w0_ / f0) : axis_;
  // Pressed further: more push; let go: at most the push w0 has along n is taken away.
  const double push = std::max(0.0, w0_.dot(n));
  return w0_ + std::max(-k_ * n.dot(x - x0_), -push) * n;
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
