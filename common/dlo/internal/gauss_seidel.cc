// Gauss-Seidel XPBD projection of the rod (dlo-and-haptics.md §3.3-3.6). Kept next to the direct
// solve as its baseline and for soft, short cables where a few sweeps converge.
#include <algorithm>

#include "common/dlo/internal/rod.h"

namespace virep::dlo::internal {

using Eigen::Quaterniond;
using Eigen::Vector3d;

SubstepForces ProjectGaussSeidel(const SubstepContext& ctx, DloState* s) {
  const DloModel& model = *ctx.model;
  const Constants& c = *ctx.c;
  const ElasticOptions& o = model.options();
  const int n = c.n, k = model.grasp_node(), kf = model.grasp_frame();
  const double h = c.h, h2 = h * h;
  const double wq_grip = ctx.wq_grip;
  double clamp_sign = 1.0, clamp_sign2 = 1.0;
  for (int it = 0; it < o.iterations; ++it) {
    // Stretch-shear (§3.3), swept away from the gripper so that its corrections reach the
    // free end within one sweep.
    const bool downward = k > n / 2;
    for (int jj = 0; jj < n; ++jj) {
      const int j = downward ? n - 1 - jj : jj;
      Vector3d& xa = s->p_WN[j];
      Vector3d& xb = s->p_WN[j + 1];
      Quaterniond& q = s->q[j];
      const double wa = s->w[j], wb = s->w[j + 1], wq = s->wq[j];
      const Vector3d C = (xb - xa) / c.l - D3(q);
      const double W = (wa + wb) / (c.l * c.l) + 4 * wq + c.alpha_s;
      if (W <= 0) continue;
      const Vector3d dl = -(C + c.alpha_s * s->lambda_s[j]) / W;
      s->lambda_s[j] += dl;
      xa -= wa * dl / c.l;
      xb += wb * dl / c.l;
      if (wq > 0) {
        const Quaterniond e3bar(0, 0, 0, -1);
        q = Add(q, Pure(dl) * q * e3bar, -2 * wq).normalized();
      }
    }
    // Bend-twist (§3.4); with an interior grasp the edges at the grasp node bend against the
    // gripper (two clamps below) instead of against each other.
    const bool interior = ctx.grip && InteriorGrasp(model);
    for (int j = 0; j + 1 < n; ++j) {
      if (interior && j == k - 1) continue;
      Quaterniond& q0 = s->q[j];
      Quaterniond& q1 = s->q[j + 1];
      const double w0 = s->wq[j], w1 = s->wq[j + 1];
      if (w0 + w1 == 0) continue;
      const Quaterniond omega = q0.conjugate() * q1;
      const Quaterniond& rest = s->rest_darboux[j];
      const Quaterniond dp = Add(omega, rest, -1.0), dm = Add(omega, rest, 1.0);
      const Vector3d C = dp.squaredNorm() < dm.squaredNorm() ? dp.vec() : dm.vec();
      Vector3d dl;
      for (int i = 0; i < 3; ++i) {
        dl[i] = -(C[i] + c.alpha_b[i] * s->lambda_b[j][i]) / (w0 + w1 + c.alpha_b[i]);
      }
      s->lambda_b[j] += dl;
      const Quaterniond q0_old = q0;
      if (w0 > 0) q0 = Add(q0, q1 * Pure(dl), -w0).normalized();
      if (w1 > 0) q1 = Add(q1, q0_old * Pure(dl), w1).normalized();
    }
    // Virtual coupling: 6-DOF XPBD spring-damper between gripper (node k, frame kf) and device.
    if (ctx.grip && ctx.coupled) {
      const double ac = 1.0 / (o.coupling_stiffness * h2);
      const double gc = o.coupling_damping / (o.coupling_stiffness * h);  // alpha beta / h
      const double wk = s->w[k];
      const Vector3d C = s->p_WN[k] - ctx.p_d;
      const Vector3d dl =
          -(C + ac * s->lambda_c + gc * (C - (s->x_prev[k] - ctx.p_d_prev))) / ((1 + gc) * wk + ac);
      s->lambda_c += dl;
      s->p_WN[k] += wk * dl;
      // Rotation: C = Vec(conj(q_d) q) ~ theta / 2, so the compliance is 1 / (4 K_r).
      if (ctx.rot_coupled) {
        const double ar = 1.0 / (4 * o.coupling_rot_stiffness * h2);
        const double gr = o.coupling_rot_damping / (o.coupling_rot_stiffness * h);
        Quaterniond& q = s->q_grip;
        const Quaterniond rel = ctx.q_d_frame.conjugate() * q;
        const double sign = rel.w() < 0 ? -1.0 : 1.0;
        const Vector3d Cr = sign * rel.vec();
        const Quaterniond relp = ctx.q_d_frame_prev.conjugate() * s->q_grip_prev;
        const Vector3d dCr = Cr - (relp.w() < 0 ? -1.0 : 1.0) * relp.vec();
        const Vector3d dr = -(Cr + ar * s->lambda_cr + gr * dCr) / ((1 + gr) * wq_grip + ar);
        s->lambda_cr += dr;
        q = Add(q, ctx.q_d_frame * Pure(dr), sign * wq_grip).normalized();
      }
    }
    // Clamp: bend-twist between the gripper orientation and edge kf (and, with an interior
    // grasp, edge k - 1) over half an edge.
    auto clamp = [&](int frame, Vector3d* lambda) {
      Quaterniond& q0 = s->q_grip;
      Quaterniond& q1 = s->q[frame];
      const double w0 = wq_grip, w1 = s->wq[frame];
      const Quaterniond omega = q0.conjugate() * q1;
      const double sign = omega.w() < 0 ? -1.0 : 1.0;
      const Vector3d C = sign * omega.vec();
      const Vector3d ab = 0.5 * c.alpha_b;
      Vector3d dl;
      for (int i = 0; i < 3; ++i) dl[i] = -(C[i] + ab[i] * (*lambda)[i]) / (w0 + w1 + ab[i]);
      *lambda += dl;
      const Quaterniond q0_old = q0;
      if (w0 > 0) q0 = Add(q0, q1 * Pure(dl), -sign * w0).normalized();
      if (w1 > 0) q1 = Add(q1, q0_old * Pure(dl), sign * w1).normalized();
      return sign;
    };
    if (ctx.grip) {
      clamp_sign = clamp(kf, &s->lambda_cb);
      if (interior) clamp_sign2 = clamp(k - 1, &s->lambda_cb2);
    }
    ProjectContacts(model, s);
  }

  // Wrench of the rod on the gripper: the forces and torques its constraints put on node k
  // and the gripper (generalized quaternion force g -> torque 1/2 Vec(g q*)).
  SubstepForces f;
  if (k > 0) f.clamp_force += s->lambda_s[k - 1] / (c.l * h2);
  if (k < n) f.clamp_force -= s->lambda_s[k] / (c.l * h2);
  const Quaterniond& qk = s->q_grip;
  Quaterniond g = Add(Quaterniond(0, 0, 0, 0), s->q[kf] * Pure(s->lambda_cb), -clamp_sign);
  if (InteriorGrasp(model)) g = Add(g, s->q[k - 1] * Pure(s->lambda_cb2), -clamp_sign2);
  f.clamp_torque = 0.5 * (g * qk.conjugate()).vec() / h2;
  if (ctx.grip && ctx.coupled) {
    f.device_force = -s->lambda_c / h2;
    const Quaterniond gc = ctx.q_d_frame * Pure(s->lambda_cr);
    f.device_torque = -0.5 * (gc * qk.conjugate()).vec() / h2;
  }
  return f;
}

}  // namespace virep::dlo::internal
