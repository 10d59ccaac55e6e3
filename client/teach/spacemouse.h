// The 3Dconnexion SpaceMouse (and every 6-DOF puck spacenavd drives) through Debian's libspnav:
// a 6-DOF velocity input without force output. The puck's deflection is a twist of the device
// pose, capped and kept inside the workspace (it moves a VirtualDevice); button 0 toggles the
// grip. Built when libspnav is found (VIREP_HAVE_SPNAV); the mapping is pure and always built.
#pragma once

#include <array>
#include <memory>

#include <Eigen/Core>

#include "client/teach/device.h"
#include "common/base/status.h"
#include "common/geometry/pose.h"

namespace virep::client {

/// Deflection per axis that means full speed (spacenavd's counts; a SpaceNavigator reads up to
/// about 350 at a firm push).
constexpr double kSpaceMouseFullScale = 350.0;

struct Twist {
  Eigen::Vector3d v{Eigen::Vector3d::Zero()};  ///< m/s, world frame
  Eigen::Vector3d w{Eigen::Vector3d::Zero()};  ///< rad/s, world frame
};

/// The twist of a puck deflection (libspnav's x, y, z, rx, ry, rz: x to the right, y up, z
/// towards the operator, rotations about them). The operator faces the world's +y with z up:
/// (x, y, z) maps to (x, -z, y), a proper rotation, so turning the puck about an axis turns the
/// gripper about the same world axis. Full scale gives the limits' speeds.
Twist TwistFromSpaceMouse(const std::array<int, 6>& axes, const VirtualDevice::Limits& limits);

/// "spacemouse": connects to spacenavd ($SPNAV_SOCKET, the socket of /etc/spnavrc, or
/// /var/run/spnav.sock). Starts at `home`, moves inside [lo, hi]. One per process (libspnav
/// keeps one connection). Read() returns false once the daemon has closed the connection.
/// @returns Unavailable when no daemon answers, one is open already, or the build has no
///          libspnav.
Result<std::unique_ptr<Device>> OpenSpaceMouse(const geometry::Pose& home, const Eigen::Vector3d& lo,
                                               const Eigen::Vector3d& hi, VirtualDevice::Limits limits = {});

}  // namespace virep::client
