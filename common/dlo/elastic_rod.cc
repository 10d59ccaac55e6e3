// Discrete Cosserat rod with substeps (dlo-and-haptics.md §3): nodes and edge frames,
// stretch-shear and bend-twist constraints with physical compliances, rigid-segment rotary
// inertia (cross-section inertia alone does not converge, §2.4a), a gripper coupled to the
// device by a 6-DOF XPBD spring-damper, contacts with speculative planes found once per frame,
// Coulomb friction (static at the position level in the direct solve of an elastic rod, sliding
// in the velocity pass), material damping. The constraints of a substep are solved directly
// (internal/direct_solver.cc: contacts as a complementarity problem) or by Gauss-Seidel sweeps
// (internal/gauss_seidel.cc).
#include <algorithm>
#include <cmath>

#include "common/dlo/dlo.h"
#include "common/dlo/internal/rod.h"
#include "common/geometry/segment_distance.h"

namespace virep::dlo::internal {

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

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

// An edge frame's rotational inertia (isotropic, as every body of the solver): a solid
// section's polar m r^2 / 2, exact for twist and rolling (the nodes carry the translational
// mass; about a transverse axis it is twice the section's rotary inertia m r^2 / 4, a
// Timoshenko-order term, (r / L)^2 of a bending mode).
double FrameInertia(const DloModel& m, const Constants& c) {
  if (m.options().solver == RodSolver::kDirect) return c.m_node * m.radius() * m.radius() / 2;
  return c.m_node * (m.radius() * m.radius() / 4 + c.l * c.l / 12);
}

// Gripper inertia about its axes: a 4 cm cube of the gripper mass.
double GripperInertia(const DloModel& m) { return m.options().gripper_mass * 0.04 * 0.04 / 6.0; }

void SetHeld(const DloModel& model, const Constants& c, bool gripped, DloState* s) {
  const int k = model.grasp_node(), kf = model.grasp_frame();
  const double m_k = (k == 0 || k == c.n) ? c.m_end : c.m_node;
  const double I_q = FrameInertia(model, c);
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

void ProjectContacts(const DloModel& model, DloState* s) {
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
  s->wq.assign(n, 1.0 / (4 * FrameInertia(model, c)));
  s->lambda_s.assign(n, Vector3d::Zero());
  s->lambda_b.assign(std::max(0, n - 1), Vector3d::Zero());
  s->contacts.clear();
  s->contacts.reserve(8 * n + 16);
  s->near_objects.reserve(64);
  s->warm.reserve(8 * n + 16);
  s->pinned_at.assign(n + 1, Vector3d::Zero());
  s->node_normal.assign(n + 1, Vector3d::Zero());
  for (int p : model.options().pinned_nodes) s->pinned_at[p] = s->p_WN[p];
  s->safe_x = s->p_WN;
  s->safe_q = s->q;
  s->q_grip = s->q_grip_prev = q0;
  s->omega_grip.setZero();
  SetHeld(model, c, true, s);
}

namespace {

// Speculative contact margin beyond the radius (m): no tunnelling below it per frame.
constexpr double kContactMargin = 0.002;
// A frame is undone when a segment is stretched by more than this (relative) ...
constexpr double kTornStrain = 0.5;
// ... or a node moves faster than this (m/s): no cable in a hand does.
constexpr double kAbsurdSpeed = 100.0;

// Stage 1: contact candidates once per frame, with a speculative margin (1 m/s moves 1 mm per
// 1 ms frame). Every node is a contact point of its own (a segment lying on a face is held at
// both ends, so its closest point cannot flip between frames), and a segment crossing an edge
// or a vertex touches between its nodes; both ends near the object with the same normal means
// nothing to cross (a cable lying on a face), so that query is skipped.
void GatherContacts(const DloModel& model, const world::Scene& scene, double dt, DloState* s) {
  const int n = model.num_segments();
  // The active set of the last frame, by (object, node or crossing edge): the warm start.
  const auto key = [n](int ob, int slot) { return ob * (2 * n + 2) + slot; };
  s->warm.clear();
  for (const auto& ct : s->contacts) {
    if (!ct.active) continue;
    s->warm.push_back({key(ct.object_index, AtNode(ct) ? ct.edge + (ct.s == 1.0) : n + 1 + ct.edge), ct.stick, ct.anchor});
  }
  size_t warm = 0;
  s->contacts.clear();
  double vmax = 0;
  for (const auto& v : s->v) vmax = std::max(vmax, v.norm());
  const double margin = model.radius() + kContactMargin + 2.0 * vmax * dt;
  const auto& objects = scene.objects();
  // Only the objects near the rod (the scene's tree; ascending, as a loop over all would be).
  scene.tree().Overlapping(geometry::BoundsOf(s->p_WN), margin, &s->near_objects);
  // Grows once per contact configuration (n + 1 node and n crossing candidates per near
  // object), then never.
  s->contacts.reserve((2 * n + 1) * s->near_objects.size());
  auto add = [&](int ob, int edge, double t, int slot, const geometry::SegmentClosestPoints& cp) {
    SimContact sc;
    // Candidates come in ascending key order, as the last frame's active ones were stored.
    const int k = key(ob, slot);
    while (warm < s->warm.size() && s->warm[warm].key < k) ++warm;
    sc.active = warm < s->warm.size() && s->warm[warm].key == k;
    const Eigen::Vector3d x = (1 - t) * s->p_WN[edge] + t * s->p_WN[edge + 1];
    sc.stick = model.position_friction() && (!sc.active || s->warm[warm].stick);
    sc.anchor = sc.active ? s->warm[warm].anchor : x;
    const world::SceneObject& object = objects[ob];
    sc.mu_s = object.friction_static >= 0 ? object.friction_static : model.options().friction_static;
    sc.mu_d = object.friction_dynamic >= 0 ? object.friction_dynamic : model.options().friction_dynamic;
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
    sc.t1 = sc.n_W.unitOrthogonal();
    sc.t2 = sc.n_W.cross(sc.t1);
    s->contacts.push_back(sc);
  };
  for (const int ob : s->near_objects) {
    const int o_i = ob;
    for (int i = 0; i <= n; ++i) {
      auto cp = geometry::PointToPolyhedron(s->p_WN[i], objects[ob].shape, margin);
      s->node_normal[i].setZero();
      if (cp) {
        add(o_i, i == n ? n - 1 : i, i == n ? 1.0 : 0.0, i, *cp);
        s->node_normal[i] = s->contacts.back().n_W;
      }
    }
    for (int j = 0; j < n; ++j) {
      const Vector3d& na = s->node_normal[j];
      const Vector3d& nb = s->node_normal[j + 1];
      if (na.squaredNorm() > 0 && nb.squaredNorm() > 0 && na.dot(nb) > 1 - 1e-9) continue;
      auto cp = geometry::SegmentToPolyhedron(s->p_WN[j], s->p_WN[j + 1], objects[ob].shape, margin);
      if (cp && cp->t > 0.05 && cp->t < 0.95) add(o_i, j, cp->t, n + 1 + j, *cp);
    }
  }
}

// Stage 2a: explicit prediction of nodes, edge frames and the gripper; multipliers reset.
void Predict(const DloModel& model, const Constants& c, const Vector3d& gravity, double gravity_share_k,
             bool grip, bool rot_coupled, const Vector3d& p_d, const Quaterniond& q_d_frame, DloState* s) {
  const ElasticOptions& o = model.options();
  const int n = c.n, k = model.grasp_node();
  const double h = c.h;
  for (int i = 0; i <= n; ++i) {
    s->x_prev[i] = s->p_WN[i];
    if (s->w[i] == 0.0) continue;
    s->v[i] += h * (i == k ? gravity_share_k : 1.0) * gravity;
    s->p_WN[i] += h * s->v[i];
  }
  if (grip && !o.coupling) s->p_WN[k] = p_d;
  for (int p : o.pinned_nodes) s->p_WN[p] = s->pinned_at[p];
  for (int j = 0; j < n; ++j) {
    s->q_prev[j] = s->q[j];
    if (s->wq[j] == 0.0) continue;
    s->q[j] = Rotated(s->q[j], h * s->omega[j]);
  }
  s->q_grip_prev = s->q_grip;
  if (grip && rot_coupled) {
    s->q_grip = Rotated(s->q_grip, h * s->omega_grip);
  } else {
    s->q_grip = q_d_frame;
  }
  for (auto& v : s->lambda_s) v.setZero();
  for (auto& v : s->lambda_b) v.setZero();
  s->lambda_c.setZero();
  s->lambda_cr.setZero();
  s->lambda_cb.setZero();
  s->lambda_cb2.setZero();
  for (auto& ct : s->contacts) {
    ct.lambda_n = 0;
    ct.lambda_t[0] = ct.lambda_t[1] = 0;
    ct.slipped = false;
    // Static friction compares with where the contact point was at the substep start.
    ct.x0 = (1 - ct.s) * s->x_prev[ct.edge] + ct.s * s->x_prev[ct.edge + 1];
  }
}

Vector3d AngularVelocity(const Quaterniond& q, const Quaterniond& q_prev, double h) {
  return RotationBetween(q_prev, q) / h;
}

// Position-level friction with rolling (direct solver): a sticking contact held the surface
// point at anchor - shift through the substep; the next substep measures its frame's turn
// afresh, so the anchor moves with the roll made.
void RollAnchors(const DloModel& model, DloState* s) {
  if (!model.rolling()) return;
  for (auto& ct : s->contacts) {
    if (ct.active && ct.stick) ct.anchor -= SurfaceShift(*s, ct, model.radius());
  }
}

// Sliding friction of the direct solver: the surface point (centre line plus the section's
// spin about its axis d3, e = d3 x a with a = -r n) slows by mu_d and sticks where it stops.
// The impulse P goes to the edge's nodes and, for a round cable, spins its frame by e . P / I
// (so a sliding cable spins up until it rolls); the surface point's mobility is
// W + e e^T / I, inverted by Sherman-Morrison.
void SlideOrStick(const DloModel& model, double h, double W, double wa, double wb, SimContact* ct, DloState* s) {
  if (ct->stick) return;  // Held at the position level.
  const bool roll = model.rolling() && s->wq[ct->edge] > 0;
  const double inv_inertia = roll ? 4.0 * s->wq[ct->edge] : 0.0;
  const Vector3d d3 = D3(s->q[ct->edge]);
  const Vector3d e = roll ? Vector3d(d3.cross(-model.radius() * ct->n_W)) : Vector3d::Zero();
  const Vector3d vc = (1 - ct->s) * s->v[ct->edge] + ct->s * s->v[ct->edge + 1];
  Vector3d vs = vc + s->omega[ct->edge].dot(d3) * e;
  vs -= vs.dot(ct->n_W) * ct->n_W;
  const Vector3d P_stop = -(vs - e * (inv_inertia * e.dot(vs) / (W + inv_inertia * e.squaredNorm()))) / W;
  const double P_max = ct->mu_d * ct->lambda_n / h;
  Vector3d P = P_stop;
  if (P_stop.norm() <= P_max) {
    ct->stick = true;
    ct->anchor = (1 - ct->s) * s->p_WN[ct->edge] + ct->s * s->p_WN[ct->edge + 1];
  } else {
    if (vs.norm() <= 1e-12) return;
    P = -vs.normalized() * P_max;
  }
  s->v[ct->edge] += wa * P;
  s->v[ct->edge + 1] += wb * P;
  if (roll) s->omega[ct->edge] += inv_inertia * e.dot(P) * d3;
}

// Stage 2c: velocities from positions; Coulomb friction at the velocity level (it only ever
// removes tangential speed, so it cannot add energy: the normal impulse lambda_n / h changed
// the contact point's velocity by W lambda_n / h; below mu_s times that the point sticks, above
// it slides with mu_d); then damping.
void VelocityPass(const DloModel& model, double h, DloState* s) {
  const ElasticOptions& o = model.options();
  const int n = model.num_segments();
  for (int i = 0; i <= n; ++i) s->v[i] = (s->p_WN[i] - s->x_prev[i]) / h;
  for (int j = 0; j < n; ++j) s->omega[j] = AngularVelocity(s->q[j], s->q_prev[j], h);
  s->omega_grip = AngularVelocity(s->q_grip, s->q_grip_prev, h);
  const bool direct = model.position_friction();
  RollAnchors(model, s);
  for (auto& ct : s->contacts) {
    if (ct.lambda_n <= 0) continue;
    const double wa = s->w[ct.edge] * (1 - ct.s), wb = s->w[ct.edge + 1] * ct.s;
    const double W = (1 - ct.s) * wa + ct.s * wb;
    if (W <= 0) continue;
    const Vector3d vc = (1 - ct.s) * s->v[ct.edge] + ct.s * s->v[ct.edge + 1];
    Vector3d dv = Vector3d::Zero();
    const double vn = vc.dot(ct.n_W);
    if (vn < 0) dv -= vn * ct.n_W;  // No restitution.
    if (direct) {
      // Sticking is held at the position level; sliding is Coulomb's.
      s->v[ct.edge] += wa * dv / W;
      s->v[ct.edge + 1] += wb * dv / W;
      SlideOrStick(model, h, W, wa, wb, &ct, s);
      continue;
    }
    const Vector3d vt = vc - vn * ct.n_W;
    const double vt_norm = vt.norm();
    const double limit = W * ct.lambda_n / h;
    if (vt_norm <= ct.mu_s * limit) {
      dv -= vt;
    } else if (vt_norm > 1e-12) {
      dv -= vt / vt_norm * std::min(ct.mu_d * limit, vt_norm);
    }
    // Spread the contact-point velocity change over the edge's nodes by their mobility.
    s->v[ct.edge] += wa * dv / W;
    s->v[ct.edge + 1] += wb * dv / W;
  }
  const double keep = std::max(0.0, 1.0 - o.damping * h);
  for (auto& v : s->v) v *= keep;
  for (auto& w : s->omega) w *= keep;
}

// Stage 3: non-finite values, a torn rod or absurd speeds mean the solve diverged.
bool Diverged(const Constants& c, const DloState& s, const StepOutput& out, bool factor_failed) {
  double worst_strain = 0, vmax = 0;
  for (int j = 0; j < c.n; ++j) {
    worst_strain = std::max(worst_strain, std::abs((s.p_WN[j + 1] - s.p_WN[j]).norm() / c.l - 1.0));
  }
  for (const auto& v : s.v) vmax = std::max(vmax, v.norm());
  return factor_failed || !AllFinite(s) || worst_strain > kTornStrain || vmax > kAbsurdSpeed ||
         !out.device.force.allFinite() || !out.device.torque.allFinite();
}

// Undoes the frame: back to the snapshot, at rest, and the last good frame's wrenches rendered
// (a zero force would be a jolt in the hand). The flags of the input survive.
void Recover(DloState* s, StepOutput* out) {
  s->p_WN = s->safe_x;
  s->q = s->safe_q;
  for (auto& v : s->v) v.setZero();
  for (auto& w : s->omega) w.setZero();
  for (auto& ct : s->contacts) ct.active = false;
  const bool rejected = out->input_rejected;
  *out = StepOutput{};
  out->device = s->last_device;
  out->clamp = s->last_clamp;
  out->input_rejected = rejected;
  out->recovered = true;
}

}  // namespace

StepOutput StepElastic(const DloModel& model, const StepInput& input, DloState* s) {
  StepOutput out;
  const ElasticOptions& o = model.options();
  const Constants c = Make(model, input.dt);
  const int n = c.n, k = model.grasp_node();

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
  const double m_k = (k == 0 || k == n) ? c.m_end : c.m_node;
  const double gravity_share_k = (o.coupling && input.grip) ? m_k / (m_k + o.gripper_mass) : 1.0;
  GatherContacts(model, *input.scene, input.dt, s);

  if (o.solver == RodSolver::kDirect) PrepareDirect(model, s);
  Wrench clamp_sum, device_sum;
  bool factor_failed = false;
  const bool rot_coupled = o.coupling && o.coupling_rotation;
  const double wq_grip = rot_coupled ? 1.0 / (4 * GripperInertia(model)) : 0.0;
  for (int sub = 0; sub < o.substeps; ++sub) {
    // The device target moves linearly (slerp in rotation) across the frame's substeps.
    const double a = double(sub + 1) / o.substeps;
    const double a_prev = double(sub) / o.substeps;
    const Vector3d p_d = (1 - a) * start.translation() + a * target.translation();
    const Quaterniond q_d_frame = q_start.slerp(a, q_target).normalized() * FrameFromGripper();
    const Vector3d p_d_prev = (1 - a_prev) * start.translation() + a_prev * target.translation();
    const Quaterniond q_d_frame_prev = q_start.slerp(a_prev, q_target).normalized() * FrameFromGripper();
    const Vector3d v_k0 = s->v[k];
    Predict(model, c, input.scene->gravity(), gravity_share_k, input.grip, rot_coupled, p_d, q_d_frame, s);
    // Stage 2b: the constraints of the substep.
    const SubstepContext ctx{&model, &c, input.grip, input.grip && o.coupling,
                             input.grip && rot_coupled, wq_grip, p_d, q_d_frame,
                             p_d_prev, q_d_frame_prev};
    SubstepForces f;
    if (o.solver == RodSolver::kDirect) {
      if (!ProjectDirect(ctx, s, &f)) {
        factor_failed = true;
        break;
      }
    } else {
      f = ProjectGaussSeidel(ctx, s);
    }
    out.contacts_unsettled = out.contacts_unsettled || !f.contacts_settled;
    VelocityPass(model, c.h, s);
    // The grasped node is the DLO's too: its weight, inertia and contacts load the gripper.
    // Coupled: what the coupling holds the gripper body with, less the gripper's own inertia
    // (its weight is compensated); kinematic: the rod's pull plus the node's weight and inertia.
    const Vector3d a_k = (s->v[k] - v_k0) / c.h;
    if (input.grip && o.coupling) {
      f.clamp_force = f.device_force + o.gripper_mass * a_k;
    } else if (input.grip) {
      f.clamp_force += m_k * (input.scene->gravity() - a_k);
    }
    clamp_sum.force += f.clamp_force;
    clamp_sum.torque += f.clamp_torque;
    device_sum.force += f.device_force;
    device_sum.torque += f.device_torque;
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

  if (Diverged(c, *s, out, factor_failed)) {
    Recover(s, &out);
  } else {
    s->last_device = out.device;
    s->last_clamp = out.clamp;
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
