// Pieces of the elastic rod shared by its two constraint projections (Gauss-Seidel sweep and the
// direct solve). Internal to common/dlo.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/dlo/dlo.h"

namespace virep::dlo::internal {

// Edge frames carry the tangent as their z axis (d3); the gripper carries it as x.
inline const Eigen::Quaterniond& FrameFromGripper() {
  static const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  return q;
}

inline Eigen::Quaterniond Pure(const Eigen::Vector3d& v) {
  return Eigen::Quaterniond(0, v.x(), v.y(), v.z());
}

/// Director d3 = q e3 q* in closed form.
inline Eigen::Vector3d D3(const Eigen::Quaterniond& q) {
  return Eigen::Vector3d(2 * (q.x() * q.z() + q.w() * q.y()), 2 * (q.y() * q.z() - q.w() * q.x()),
                         q.w() * q.w() - q.x() * q.x() - q.y() * q.y() + q.z() * q.z());
}

/// a + s b on the quaternion coefficients.
inline Eigen::Quaterniond Add(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double s) {
  return Eigen::Quaterniond(a.w() + s * b.w(), a.x() + s * b.x(), a.y() + s * b.y(),
                            a.z() + s * b.z());
}

/// Per-frame constants of the rod (SI units).
struct Constants {
  int n;                    // edges
  double l, h;              // rest edge length, substep
  double alpha_s;           // stretch compliance / h^2
  Eigen::Vector3d alpha_b;  // bend-twist compliances / h^2
  double m_node, m_end;
};

/// What one substep's projection needs besides the state.
struct SubstepContext {
  const DloModel* model;
  const Constants* c;
  bool grip;                        // the gripper holds node k
  bool coupled;                     // virtual coupling of node k (else kinematic)
  bool rot_coupled;                 // rotational coupling of the gripper (else kinematic)
  double wq_grip;                   // gripper quaternion inverse mass (0: kinematic)
  Eigen::Vector3d p_d;              // device position this substep
  Eigen::Quaterniond q_d_frame;     // device orientation in the edge-frame convention
  Eigen::Vector3d p_d_prev;         // ... at the previous substep (the coupling damps the
  Eigen::Quaterniond q_d_frame_prev;  // velocity relative to the device, not to the world)
};

/// Wrenches of one substep (world frame, N and N m): of the rod on the gripper (about node k)
/// and of the coupling on the device.
struct SubstepForces {
  Eigen::Vector3d clamp_force{Eigen::Vector3d::Zero()};
  Eigen::Vector3d clamp_torque{Eigen::Vector3d::Zero()};
  Eigen::Vector3d device_force{Eigen::Vector3d::Zero()};
  Eigen::Vector3d device_torque{Eigen::Vector3d::Zero()};
  bool contacts_settled{true};  ///< The active set became consistent (direct solver).
};

/// True when the grasp is inside the rod: then both edges at the grasp node bend against the
/// gripper over half an edge (two clamps) instead of against each other.
inline bool InteriorGrasp(const DloModel& m) {
  return m.grasp_node() > 0 && m.grasp_node() < m.num_segments();
}

/// Gauss-Seidel XPBD sweeps (dlo-and-haptics.md §3.3-3.6): `iterations` sweeps over stretch,
/// bend, coupling, clamp and contacts.
SubstepForces ProjectGaussSeidel(const SubstepContext& ctx, DloState* s);

/// One Newton step per iteration on all rod, clamp, coupling and engaged contact
/// constraints at once (a banded system in the multipliers), the contact set (normal and
/// sticking) settled by active-set rounds; forces->contacts_settled says whether it was.
/// @returns false if the system could not be factored (the caller recovers the state).
bool ProjectDirect(const SubstepContext& ctx, DloState* s, SubstepForces* forces);

/// Sorts the frame's contact candidates by edge for the direct solve (once per frame).
void PrepareDirect(const DloModel& model, DloState* s);

/// Non-penetration (lambda_n >= 0) for every candidate, at the current positions.
/// (The Gauss-Seidel sweeps' contact pass; the direct solve settles contacts in the system.)
void ProjectContacts(const DloModel& model, DloState* s);

}  // namespace virep::dlo::internal
