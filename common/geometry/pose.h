// Rigid poses (Eigen isometries) and the one place where [w, x, y, z] quaternions are read or
// written.
#pragma once

#include <array>

#include <Eigen/Geometry>

#include "common/base/status.h"

namespace virep::geometry {

/// A rigid transform X_AB: the pose of frame B measured and expressed in frame A.
using Pose = Eigen::Isometry3d;

/// Builds X_AB from a position p_AB (m) and a quaternion given as [w, x, y, z].
/// @returns InvalidArgument if a value is not finite or the quaternion's norm is not within
///          `norm_tolerance` of 1 (we never silently renormalize a badly scaled input).
Result<Pose> PoseFromPositionQuaternion(const Eigen::Vector3d& p, const std::array<double, 4>& wxyz,
                                        double norm_tolerance = 1e-3);

/// The quaternion of X_AB's rotation as [w, x, y, z], with w >= 0.
std::array<double, 4> QuaternionWxyz(const Pose& X_AB);

/// Builds a pose from a position and a rotation matrix (assumed orthonormal).
Pose MakePose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity());

/// True if every coefficient of `v` is finite.
bool AllFinite(const Eigen::Ref<const Eigen::MatrixXd>& v);

}  // namespace virep::geometry
