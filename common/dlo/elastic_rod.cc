// Discrete Cosserat rod solved by XPBD with substeps (dlo-and-haptics.md §3): nodes and edge
// frames, stretch-shear and bend-twist constraints with physical compliances, rigid-segment
// rotary inertia (cross-section inertia alone does not converge, §2.4a), a gripper coupled to
// the device by a 6-DOF XPBD spring-damper, contacts with speculative planes found once per
// frame, Coulomb friction (static and dynamic) in the velocity pass.
#include <algorithm>
#include <cmath>

#include "common/dlo/dlo.h"
#include "common/geometry/segment_distance.h"

namespace virep::dlo::internal {

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

// Edge frames carry the tangent as their z axis (d3); the gripper carries it as x.
const Quaterniond& FrameFromGripper() {
  static const Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitY()));
  return q;
}

Quaterniond Pure(const Vector3d& v) { return Quaterniond(0, v.x(), v.y(), v.z()); }

Vector3d D3(const Quaterniond& q) {
  return Vector3d(2 * (q.x() * q.z() + q.w() * q.y()), 2 * (q.y() * q.z() - q.w() * q.x()),
                  q.w() * q.w() - q.x() * q.x() - q.y() * q.y() + q.z() * q.z());
}

Quaterniond Add(const Quaterniond& a, const Quaterniond& b, double s) {
  return Quaterniond(a.w() + s * b.w(), a.x() + s * b.x(), a.y() + s * b.y(), a.z() + s * b.z());
}

struct Constants {
  int n;            // edges
  double l, h;
  double alpha_s;   // stretch compliance / h^2
  Vector3d alpha_b; // bend-twist compliances / h^2
  double m_node, m_end;
};

Constants Make(const DloModel& m, double dt) {
  Constants c;
  c.n = m.num_segments();
  c.l = m.segment_length();
  c.h = dt / m.options().substeps;
  const double r = m.radius();
  const double A = M_PI * r * r, I = M_PI * r * r * r * r / 4.0, J = 2.0 * I;
  const double h2 = c.h * c.h;
  c.alpha_s = m.options().inextensible ? 0.0 : 1.0 / (m.youngs_modulus() * A * c.l) / h2;
  const double E = m.youngs_modulus(), G = m.shear_modulus();
  c.alpha_b = Vector3d(c.l / (4 * E * I), c.l / (4 * E * I), c.l / (4 * G * J)) / h2;
  if (m.kind() == DloKind::kRigid) {
    // The rigid RLO as a proxy body: every constraint of the rod is hard.
    c.alpha_s = 0.0;
    c.alpha_b.setZero();
  }
  c.m_node = m.density() * A * c.l;
  c.m_end = 0.5 * c.m_node;
  return c;
}

// Gripper inertia about its axes: a 4 cm cube of the gripper mass.
double GripperInertia(const DloModel& m) { return m.options().gripper_mass * 0.04 * 0.04 / 6.0; }

void SetHeld(const DloModel& model, const Constants& c, bool gripped, DloState* s) {
  const int k = model.grasp_node(), kf = model.grasp_frame();
  const double m_k = (k == 0 || k == c.n) ? c.m_end : c.m_node;
  const double r = model.radius();
  const double I_q = c.m_node * (r * r / 4 + c.l * c.l / 12);
  const ElasticOptions& o = model.options();
  // The clamp holds node k; the rod's first edge bends against the gripper's orientation
  // through a half-edge bend-twist constraint (no rigid first edge), so frame kf stays free.
  s->wq[kf] = 1.0 / (4 * I_q);
  if (!gripped) {
    s->w[k] = 1.0 / m_k;
  } else if (o.coupling) {
    s->w[k] = 1.0 / (m_k + o.gripper_mass);
  } else {
    s->w[k] = 0.0;
  }
  for (int p : o.pinned_nodes) s->w[p] = 0.0;
  for (int f : o.pinned_frames) s->wq[f] = 0.0;
}

bool AllFinite(const DloState& s) {
  for (const auto& x : s.p_WN) if (!x.allFinite()) return false;
  for (const auto& q : s.q) if (!q.coeffs().allFinite()) return false;
  for (const auto& v : s.v) if (!v.allFinite()) return false;
  return true;
}

}  // namespace

void InitElastic(const DloModel& model, const geometry::Pose& X_WG, DloState* s) {
  const Constants c = Make(model, 1e-3);
  const int n = c.n;
  s->v.assign(n + 1, Vector3d::Zero());
  s->x_prev = s->p_WN;
  const Quaterniond q0 = Quaterniond(X_WG.linear()).normalized() * FrameFromGripper();
  s->q.assign(n, q0);
  s->q_prev = s->q;
  s->rest_darboux.assign(std::max(0, n - 1), Quaterniond::Identity());
  s->omega.assign(n, Vector3d::Zero());
  s->w.assign(n + 1, 1.0 / c.m_node);
  s->w.front() = s->w.back() = 1.0 / c.m_end;
  const double r = model.radius();
  s->wq.assign(n, 1.0 / (4 * c.m_node * (r * r / 4 + c.l * c.l / 12)));
  s->lambda_s.assign(n, Vector3d::Zero());
  s->lambda_b.assign(std::max(0, n - 1), Vector3d::Zero());
  s->contacts.clear();
  s->contacts.reserve(8 * n + 16);
  s->pinned_at.assign(n + 1, Vector3d::Zero());
  for (int p : model.options().pinned_nodes) s->pinned_at[p] = s->p_WN[p];
  s->safe_x = s->p_WN;
  s->safe_q = s->q;
  s->q_grip = s->q_grip_prev = q0;
  s->omega_grip.setZero();
  SetHeld(model, c, true, s);
}

StepOutput StepElastic(const DloModel& model, const StepInput& input, DloState* s) {
  StepOutput out;
  const ElasticOptions& o = model.options();
  const Constants c = Make(model, input.dt);
  const int n = c.n, k = model.grasp_node(), kf = model.grasp_frame();
  const double h = c.h;
  const double h2 = h * h;

  // A non-finite device pose never enters the simulation.
  geometry::Pose target = input.X_WD;
  if (!target.matrix().allFinite()) {
    target = s->X_WD_last;
    out.input_rejected = true;
  }
  const geometry::Pose start = s->X_WD_last;
  const Quaterniond q_start(start.linear()), q_target(target.linear());
  s->gripped = input.grip;
  SetHeld(model, c, input.grip, s);
  s->safe_x = s->p_WN;
  s->safe_q = s->q;
  const Vector3d gravity = input.scene ? input.scene->gravity() : Vector3d(0, 0, -9.81);
  const double m_k = (k == 0 || k == n) ? c.m_end : c.m_node;
  const double gravity_share_k = (o.coupling && input.grip) ? m_k / (m_k + o.gripper_mass) : 1.0;

  // Contacts: candidate planes once per frame with a speculative margin (no tunnelling below
  // the margin per frame: 1 m/s moves 1 mm per 1 ms frame).
  s->contacts.clear();
  if (input.scene) {
    double vmax = 0;
    for (const auto& v : s->v) vmax = std::max(vmax, v.norm());
    const double margin = model.radius() + 0.002 + 2.0 * vmax * input.dt;
    const auto& objects = input.scene->objects();
    // Grows once per scene (n + 1 node and n crossing candidates per object), then never.
    s->contacts.reserve((2 * n + 1) * objects.size());
    auto add = [&](int ob, int edge, double t, const geometry::SegmentClosestPoints& cp) {
      SimContact sc;
      sc.object_index = ob;
      sc.edge = edge;
      sc.s = t;
      if (cp.distance > 1e-9 && !cp.penetrating) {
        sc.n_W = (cp.p_WX - cp.p_WY) / cp.distance;
      } else {
        int f = -1;
        objects[ob].shape.SignedPlaneDistance(cp.p_WX, &f);
        sc.n_W = objects[ob].shape.faces()[f].normal;
      }
      sc.p_WY = cp.p_WY;
      s->contacts.push_back(sc);
    };
    for (size_t ob = 0; ob < objects.size(); ++ob) {
      const int o_i = static_cast<int>(ob);
      // Every node is a contact point of its own (a segment lying on a face is held at both
      // ends, so its closest point cannot flip from one end to the other between frames) ...
      for (int i = 0; i <= n; ++i) {
        auto cp = geometry::SegmentToPolyhedron(s->p_WN[i], s->p_WN[i], objects[ob].shape, margin);
        if (cp) add(o_i, i == n ? n - 1 : i, i == n ? 1.0 : 0.0, *cp);
      }
      // ... and a segment crossing an edge or a vertex of the object touches between its nodes.
      for (int j = 0; j < n; ++j) {
        auto cp = geometry::SegmentToPolyhedron(s->p_WN[j], s->p_WN[j + 1], objects[ob].shape, margin);
        if (cp && cp->t > 0.05 && cp->t < 0.95) add(o_i, j, cp->t, *cp);
      }
    }
  }

  Wrench clamp_sum, device_sum;
  for (int sub = 0; sub < o.substeps; ++sub) {
    const double a = double(sub + 1) / o.substeps;
    const Vector3d p_d = (1 - a) * start.translation() + a * target.translation();
    const Quaterniond q_d = q_start.slerp(a, q_target).normalized();
    const Quaterniond q_d_frame = q_d * FrameFromGripper();

    // Predict.
    for (int i = 0; i <= n; ++i) {
      s->x_prev[i] = s->p_WN[i];
      if (s->w[i] == 0.0) continue;
      s->v[i] += h * (i == k ? gravity_share_k : 1.0) * gravity;
      s->p_WN[i] += h * s->v[i];
    }
    if (input.grip && !o.coupling) s->p_WN[k] = p_d;
    for (int p : o.pinned_nodes) s->p_WN[p] = s->pinned_at[p];
    for (int j = 0; j < n; ++j) {
      s->q_prev[j] = s->q[j];
      if (s->wq[j] == 0.0) continue;
      s->q[j] = Add(s->q[j], Pure(s->omega[j]) * s->q[j], 0.5 * h).normalized();
    }
    const bool rot_coupled = o.coupling && o.coupling_rotation;
    const double wq_grip = rot_coupled ? 1.0 / (4 * GripperInertia(model)) : 0.0;
    s->q_grip_prev = s->q_grip;
    if (input.grip && rot_coupled) {
      s->q_grip = Add(s->q_grip, Pure(s->omega_grip) * s->q_grip, 0.5 * h).normalized();
    } else {
      s->q_grip = q_d_frame;
    }
    Vector3d lambda_cb = Vector3d::Zero();
    double clamp_sign = 1.0;
    for (auto& v : s->lambda_s) v.setZero();
    for (auto& v : s->lambda_b) v.setZero();
    Vector3d lambda_c = Vector3d::Zero(), lambda_cr = Vector3d::Zero();
    for (auto& ct : s->contacts) {
      ct.lambda_n = 0;
      // Static friction compares with where the contact point was at the substep start.
      ct.x0 = (1 - ct.s) * s->x_prev[ct.edge] + ct.s * s->x_prev[ct.edge + 1];
    }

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
      // Bend-twist (§3.4).
      for (int j = 0; j + 1 < n; ++j) {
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
      if (input.grip && o.coupling) {
        const double ac = 1.0 / (o.coupling_stiffness * h2);
        const double gc = o.coupling_damping / (o.coupling_stiffness * h);  // alpha beta / h
        const double wk = s->w[k];
        const Vector3d C = s->p_WN[k] - p_d;
        const Vector3d dl = -(C + ac * lambda_c + gc * (s->p_WN[k] - s->x_prev[k])) / ((1 + gc) * wk + ac);
        lambda_c += dl;
        s->p_WN[k] += wk * dl;
        // Rotation: C = Vec(conj(q_d) q) ~ theta / 2, so the compliance is 1 / (4 K_r).
        if (rot_coupled) {
        const double ar = 1.0 / (4 * o.coupling_rot_stiffness * h2);
        const double gr = o.coupling_rot_damping / (o.coupling_rot_stiffness * h);
        Quaterniond& q = s->q_grip;
        Quaterniond rel = q_d_frame.conjugate() * q;
        const double sign = rel.w() < 0 ? -1.0 : 1.0;
        const Vector3d Cr = sign * rel.vec();
        const Quaterniond relp = q_d_frame.conjugate() * s->q_grip_prev;
        const Vector3d dCr = Cr - (relp.w() < 0 ? -1.0 : 1.0) * relp.vec();
        const Vector3d dr = -(Cr + ar * lambda_cr + gr * dCr) / ((1 + gr) * wq_grip + ar);
        lambda_cr += dr;
        q = Add(q, q_d_frame * Pure(dr), sign * wq_grip).normalized();
        }
      }
      // Clamp: bend-twist between the gripper orientation and edge kf over half an edge.
      if (input.grip) {
        Quaterniond& q0 = s->q_grip;
        Quaterniond& q1 = s->q[kf];
        const double w0 = wq_grip, w1 = s->wq[kf];
        const Quaterniond omega = q0.conjugate() * q1;
        const double sign = omega.w() < 0 ? -1.0 : 1.0;
        const Vector3d C = sign * omega.vec();
        const Vector3d ab = 0.5 * c.alpha_b;
        Vector3d dl;
        for (int i = 0; i < 3; ++i) dl[i] = -(C[i] + ab[i] * lambda_cb[i]) / (w0 + w1 + ab[i]);
        lambda_cb += dl;
        const Quaterniond q0_old = q0;
        if (w0 > 0) q0 = Add(q0, q1 * Pure(dl), -sign * w0).normalized();
        if (w1 > 0) q1 = Add(q1, q0_old * Pure(dl), sign * w1).normalized();
        clamp_sign = sign;
      }
      // Contacts (non-penetration, lambda_n >= 0) and static friction.
      for (auto& ct : s->contacts) {
        Vector3d& xa = s->p_WN[ct.edge];
        Vector3d& xb = s->p_WN[ct.edge + 1];
        const double wa = s->w[ct.edge] * (1 - ct.s), wb = s->w[ct.edge + 1] * ct.s;
        const double W = (1 - ct.s) * wa + ct.s * wb;
        if (W <= 0) continue;
        const Vector3d x = (1 - ct.s) * xa + ct.s * xb;
        const double C = ct.n_W.dot(x - ct.p_WY) - model.radius();
        if (C < 0 || ct.lambda_n > 0) {
          const double lambda = std::max(ct.lambda_n - C / W, 0.0);
          const double dl = lambda - ct.lambda_n;
          ct.lambda_n = lambda;
          xa += wa * dl * ct.n_W;
          xb += wb * dl * ct.n_W;
        }
      }
    }

    // Velocities from positions; friction and damping in the velocity pass.
    for (int i = 0; i <= n; ++i) s->v[i] = (s->p_WN[i] - s->x_prev[i]) / h;
    for (int j = 0; j < n; ++j) {
      Quaterniond dq = s->q[j] * s->q_prev[j].conjugate();
      if (dq.w() < 0) dq.coeffs() *= -1.0;
      s->omega[j] = 2.0 * dq.vec() / h;
    }
    {
      Quaterniond dq = s->q_grip * s->q_grip_prev.conjugate();
      if (dq.w() < 0) dq.coeffs() *= -1.0;
      s->omega_grip = 2.0 * dq.vec() / h;
    }
    for (const auto& ct : s->contacts) {
      if (ct.lambda_n <= 0) continue;
      const double wa = s->w[ct.edge] * (1 - ct.s), wb = s->w[ct.edge + 1] * ct.s;
      const double W = (1 - ct.s) * wa + ct.s * wb;
      if (W <= 0) continue;
      const Vector3d vc = (1 - ct.s) * s->v[ct.edge] + ct.s * s->v[ct.edge + 1];
      Vector3d dv = Vector3d::Zero();
      const double vn = vc.dot(ct.n_W);
      if (vn < 0) dv -= vn * ct.n_W;  // No restitution.
      const Vector3d vt = vc - vn * ct.n_W;
      const double vt_norm = vt.norm();
      // Coulomb friction at the velocity level (only ever removes tangential speed, so it
      // cannot add energy): the normal impulse lambda_n / h changed the contact point's
      // velocity by W lambda_n / h; below mu_s times that the point sticks, above it slides
      // with mu_d.
      const double limit = W * ct.lambda_n / h;
      if (vt_norm <= o.friction_static * limit) {
        dv -= vt;
      } else if (vt_norm > 1e-12) {
        dv -= vt / vt_norm * std::min(o.friction_dynamic * limit, vt_norm);
      }
      // Spread the contact-point velocity change over the edge's nodes by their mobility.
      s->v[ct.edge] += wa * dv / W;
      s->v[ct.edge + 1] += wb * dv / W;
    }
    const double keep = std::max(0.0, 1.0 - o.damping * h);
    for (auto& v : s->v) v *= keep;
    for (auto& w : s->omega) w *= keep;

    // Wrench of the rod on the gripper: the forces and torques its constraints put on node k
    // and frame kf (generalized quaternion force g -> torque 1/2 Vec(g q*)).
    Vector3d f = Vector3d::Zero();
    if (k > 0) f += s->lambda_s[k - 1] / (c.l * h2);
    if (k < n) f -= s->lambda_s[k] / (c.l * h2);
    // Torque of the rod on the gripper: the clamp constraint's generalized force on q_grip,
    // -q_kf (0, lambda) (q_grip plays q0), mapped to a torque by 1/2 Vec(g q_grip*).
    const Quaterniond& qk = s->q_grip;
    const Quaterniond g = Add(Quaterniond(0, 0, 0, 0), s->q[kf] * Pure(lambda_cb), -clamp_sign);
    const Vector3d tau = 0.5 * (g * qk.conjugate()).vec() / h2;
    clamp_sum.force += f;
    clamp_sum.torque += tau;
    if (input.grip && o.coupling) {
      device_sum.force -= lambda_c / h2;
      const Quaterniond gc = q_d_frame * Pure(lambda_cr);
      device_sum.torque -= 0.5 * (gc * qk.conjugate()).vec() / h2;
    }
  }
  out.clamp.force = clamp_sum.force / o.substeps;
  out.clamp.torque = clamp_sum.torque / o.substeps;
  if (o.coupling) {
    out.device.force = device_sum.force / o.substeps;
    out.device.torque = device_sum.torque / o.substeps;
  } else {
    out.device = out.clamp;
  }
  for (const auto& ct : s->contacts) out.contacts += ct.lambda_n > 0;

  // Divergence: non-finite values, a torn rod or absurd speeds undo the frame.
  double worst_strain = 0, vmax = 0;
  for (int j = 0; j < n; ++j) {
    worst_strain = std::max(worst_strain, std::abs((s->p_WN[j + 1] - s->p_WN[j]).norm() / c.l - 1.0));
  }
  for (const auto& v : s->v) vmax = std::max(vmax, v.norm());
  if (!AllFinite(*s) || worst_strain > 0.5 || vmax > 100.0 || !out.device.force.allFinite() ||
      !out.device.torque.allFinite()) {
    s->p_WN = s->safe_x;
    s->q = s->safe_q;
    for (auto& v : s->v) v.setZero();
    for (auto& w : s->omega) w.setZero();
    out = StepOutput{};
    out.recovered = true;
  }
  if (out.device.force.norm() > o.max_force) {
    out.device.force *= o.max_force / out.device.force.norm();
    out.force_clamped = true;
  }
  s->X_WD_last = target;
  s->X_WG.translation() = s->p_WN[k];
  s->X_WG.linear() = (s->q_grip * FrameFromGripper().conjugate()).normalized().toRotationMatrix();
  s->time += input.dt;
  return out;
}

}  // namespace virep::dlo::internal
