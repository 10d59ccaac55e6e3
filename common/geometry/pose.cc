#include "common/geometry/pose.h"

#include <cmath>
#include <sstream>

namespace virep::geometry {

Result<Pose> PoseFromPositionQuaternion(const Eigen::Vector3d& p, const std::array<double, 4>& wxyz,
                                        double norm_tolerance) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(p[i])) return Status::InvalidArgument("position is not finite");
  }
  for (double c : wxyz) {
    if (!std::isfinite(c)) return Status::InvalidArgument("quaternion is not finite");
  }
  // Eigen's constructor takes (w, x, y, z) although it stores (x, y, z, w).
  const Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > norm_tolerance) {
    std::ostringstream msg;
    msg << "quaternion [w, x, y, z] is not unit (norm " << norm << ")";
    return Status::InvalidArgument(msg.str());
  }
  return MakePose(p, q.normalized().toRotationMatrix());
}

std::array<double, 4> QuaternionWxyz(const Pose& X_AB) {
  Eigen::Quaterniond q(X_AB.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return {q.w(), q.x(), q.y(), q.z()};
}

Pose MakePose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

bool AllFinite(const Eigen::Ref<const Eigen::MatrixXd>& v) { return v.allFinite(); }

}  // namespace virep::geometry
