// Pieces of the elastic rod shared by its two constraint projections (Gauss-Seidel sweep and the
// direct solve). Internal to common/dlo.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/dlo/dlo.h"
#include "common/dlo/internal/block3.h"

namespace virep::dlo::internal {

// Edge frames carry the tangent as their z axis (d3); the gripper carries it as x.
inline const Eigen::Quaterniond& FrameFromGripper() {
  static const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  return q;
}

inline Eigen::Quaterniond Pure(const Eigen::Vector3d& v) {
  return Eigen::Quaterniond(0, v.x(), v.y(), v.z());
}

/// Director d3 = q e3 q* in closed form. (x and y are stored as one packet: Eigen reads them
/// so, and two scalar stores read back as one packet stall; block3.h.)
inline Eigen::Vector3d D3(const Eigen::Quaterniond& q) {
  Eigen::Vector3d d;
  Store2(d.data(), Packet2{2 * (q.x() * q.z() + q.w() * q.y()), 2 * (q.y() * q.z() - q.w() * q.x())});
  d.z() = q.w() * q.w() - q.x() * q.x() - q.y() * q.y() + q.z() * q.z();
  return d;
}

/// a + s b on the quaternion coefficients.
inline Eigen::Quaterniond Add(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double s) {
  return Eigen::Quaterniond(a.w() + s * b.w(), a.x() + s * b.x(), a.y() + s * b.y(),
                            a.z() + s * b.z());
}

/// Rotation vector (world frame) from q_prev to q: the exact logarithm theta = 2 asin|v| along
/// v of dq = q q_prev* (w >= 0), by its series in |v|^2 for the small turns of a substep. (The
/// small-angle 2 v and the first-order update below lose phi^2 / 8 of a spin per substep: a
/// cable rolling at 125 rad/s braked by 1 % per 100 ms.)
inline Eigen::Vector3d RotationBetween(const Eigen::Quaterniond& q_prev, const Eigen::Quaterniond& q) {
  Eigen::Quaterniond dq = q * q_prev.conjugate();
  if (dq.w() < 0) dq.coeffs() *= -1.0;
  const double x = dq.vec().squaredNorm();  // sin^2(theta / 2)
  if (x > 1e-2) return 2.0 * std::asin(std::min(1.0, std::sqrt(x))) / std::sqrt(x) * dq.vec();
  return 2.0 * (1 + x * (1.0 / 6 + x * (3.0 / 40 + x * 5.0 / 112))) * dq.vec();  // asin(u) / u
}

/// q turned by the rotation vector theta (world frame), exactly: (1, tan(|theta| / 2) / |theta|
/// theta) q normalised, tan(y) / y by its series for a substep's small turn.
inline Eigen::Quaterniond Rotated(const Eigen::Quaterniond& q, const Eigen::Vector3d& theta) {
  const double y2 = 0.25 * theta.squaredNorm();  // (|theta| / 2)^2
  double c;
  if (y2 > 1e-2) {
    const double y = std::sqrt(y2);
    c = y < 1.5 ? std::tan(y) / y : 1.0;  // Beyond a turn of 3 rad a substep is nonsense anyway.
  } else {
    c = 1 + y2 * (1.0 / 3 + y2 * (2.0 / 15 + y2 * 17.0 / 315));
  }
  return Add(q, Pure(theta) * q, 0.5 * c).normalized();
}

/// Rolling: how far the cable's surface point of a contact (at a = -r n from the centre line)
/// moved with its section's turn about the cable's axis d3 since the substep start. A sticking
/// contact holds centre line plus this shift at its anchor, so a turn of the section about its
/// axis is a roll, not a slip. (A bending turn of the section moves its surface fibres by
/// strain, not the contact: it is left out.)
inline Eigen::Vector3d SurfaceShift(const DloState& s, const SimContact& ct, double radius) {
  const Eigen::Vector3d d3 = D3(s.q[ct.edge]);
  return RotationBetween(s.q_prev[ct.edge], s.q[ct.edge]).dot(d3) * d3.cross(-radius * ct.n_W);
}

/// A contact at a node (its edge's end, s = 0 or 1) rather than between the edge's nodes.
inline bool AtNode(const SimContact& ct) { return ct.s == 0.0 || ct.s == 1.0; }

/// Spring stiffness (N/m) of an elastic rod's contact: contact_stiffness per length times the
/// length of cable it stands for (an end node half an edge, like its mass, so a uniform cable's
/// contact forces are all in the same ratio to its weight); 0: hard (the rigid proxy's).
inline double ContactStiffness(const DloModel& m, const SimContact& ct) {
  const double k_n = m.kind() == DloKind::kElastic ? m.options().contact_stiffness : 0.0;
  const bool end = (ct.edge == 0 && ct.s == 0.0) || (ct.edge == m.num_segments() - 1 && ct.s == 1.0);
  const double l = m.segment_length();
  return k_n > 0 ? k_n * (end ? 0.5 * l : l) : 0.0;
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
