// Direct solve of the rod's constraints (dlo-and-haptics.md §3.8, after Deul et al. 2018): all
// stretch-shear, bend-twist, clamp, coupling and engaged contact constraints of a substep
// (the contact set settled as a complementarity problem, SettleActiveSet) form one system (J W J^T + alpha~) dlambda = -(C + alpha~ lambda) in the multipliers. Ordered
// along the rod it is banded, so an envelope LDL^T solves it in O(N). One Newton step per
// iteration makes the stiffness independent of the budget (Gauss-Seidel needs ~N^2 sweeps for a
// stiff rod). Bodies are nodes (translation) and edge frames / gripper (rotation vector, world
// frame, q <- (1, dtheta / 2) q), so every Jacobian block is 3x3 and every mass is isotropic.
#include <algorithm>
#include <cmath>

#include "common/dlo/internal/block3.h"
#include "common/dlo/internal/envelope_ldlt.h"
#include "common/dlo/internal/rod.h"

namespace virep::dlo::internal {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

constexpr int kMaxSlots = 3;
constexpr double kMaxTurn = 0.3;  // rad per Newton step
// Active-set rounds (solves) per Newton step at most (measured: 1 is the rule, 2 when a contact
// engages; a cable peeling off or landing on many nodes at once takes up to ~40), and how many
// of them may release every pulling contact at once.
constexpr int kMaxRounds = 64;
constexpr int kReleaseAllRounds = 8;
// An inactive candidate engages when the step would push it this far into its object (m).
constexpr double kEngageTolerance = 1e-9;
// Envelope blocks reserved per block row (a rod constraint needs 3; contacts widen a few).
constexpr int kEnvelopeWidth = 8;

// One scalar constraint row. (Kept small: a frame writes and reads ~3 per constraint, and
// a server steps many rods in turn on one core, so the solver's working set is its speed.)
struct Row {
  double compliance;  // alpha~ / (1 + gamma): XPBD damping divided through (keeps A symmetric)
  double rhs;         // -(C + alpha~ lambda + gamma dC) / (1 + gamma)
  double* lambda;     // the multiplier accumulated over the substep's Newton steps
};

// What a contact candidate's three rows (normal, two tangents) need to be switched in place.
struct ContactRows {
  double gap[3];      // C at the last build (normal: n . (x - p) - r, tangential: t . (x - anchor))
  double compliance;  // alpha~ of the engaged contact
  // Its bodies are its nodes (one at a node, the edge's two between them), then the edge's
  // frame (rolling); grad[slot][i] = d C_i / d body(slot) (x for a node, theta for the frame).
  int nodes;
  Vector3d grad[kMaxSlots][3];
};

// A constraint of 3 rows and its 3x3 gradient blocks on up to three bodies (row i of G[b] is
// the gradient of row i on body b). A contact is one row padded with two decoupled rows (zero
// gradient, unit compliance) so that every block of the system is 3x3. Built field by field
// (no zeroing constructor: a frame builds ~2 per edge).
struct Group {
  Group() {}  // NOLINT: leaves the members to BuildRows
  int row0, nb;
  int contact;     // index into DloState::contacts, or -1
  int contact_nb;  // bodies of an engaged contact: its nodes (and its frame, rolling)
  int body[kMaxSlots];
  double scalar[kMaxSlots];  // G[b] = scalar[b] I when nonzero (node blocks; G[b] is not set)
  Matrix3d G[kMaxSlots];
};

// A contact's spring (ContactStiffness: the same ratio of force to weight everywhere along a
// uniform cable, so the friction cone is met everywhere at once) in XPBD form alpha~ =
// 1 / (k h^2); the rigid proxy's contacts are hard.
double ContactCompliance(const DloModel& m, const Constants& c, const SimContact& ct) {
  const double k = ContactStiffness(m, ct);
  return k > 0 ? 1.0 / k / (c.h * c.h) : 0.0;
}

// Bend-twist violation of the Darboux vector omega against the rest one (nearer sheet).
Vector3d BendTwist(const Quaterniond& omega, const Quaterniond& rest) {
  const Quaterniond dp = Add(omega, rest, -1.0), dm = Add(omega, rest, 1.0);
  return dp.squaredNorm() < dm.squaredNorm() ? dp.vec() : dm.vec();
}

// Couples one row of a contact group (its gradient, compliance and right-hand side) or
// decouples it in place (zero gradient, unit compliance, right-hand side -lambda: its multiplier
// goes to 0), so switching never rebuilds the system's structure.
void SetContactRow(bool on, int i, const ContactRows& c, Group* g, Row* r) {
  for (int b = 0; b < g->contact_nb; ++b) {
    g->G[b].row(i) = on ? Eigen::RowVector3d(c.grad[b][i].transpose()) : Eigen::RowVector3d::Zero();
  }
  r->compliance = on ? c.compliance : 1.0;
  r->rhs = on ? -(c.gap[i] + c.compliance * *r->lambda) : -*r->lambda;
}

// A contact group (rows r[0..2]: normal, two tangents) off, sliding (normal row only) or
// sticking (all three).
void SetContactMode(bool active, bool stick, const ContactRows& c, Group* g, Row* r) {
  g->nb = active ? (stick ? g->contact_nb : c.nodes) : 0;  // A sliding contact does not turn the frame.
  SetContactRow(active, 0, c, g, &r[0]);
  SetContactRow(active && stick, 1, c, g, &r[1]);
  SetContactRow(active && stick, 2, c, g, &r[2]);
}

Matrix3d Skew(const Vector3d& v) {
  Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// The quaternion of the same rotation with w >= 0 (the double cover's nearer sheet).
Quaterniond Positive(Quaterniond q) {
  if (q.w() < 0) q.coeffs() *= -1.0;
  return q;
}

// d Vec(q0* q1) / d theta_1 for q1 <- (1, theta_1 / 2) q1, with Omega = q0* q1 (and -d/d theta_0).
Matrix3d RelativeJacobian(const Quaterniond& q0, const Quaterniond& omega) {
  return 0.5 * (omega.w() * Matrix3d::Identity() - Skew(omega.vec())) *
         q0.toRotationMatrix().transpose();
}

}  // namespace

struct DirectWorkspace {
  std::vector<Row> rows;
  std::vector<Group> groups;
  std::vector<ContactRows> contact_rows;  // by contact index (DloState::contacts)
  std::vector<int> first;
  std::vector<int> body_start, body_fill;
  std::vector<std::pair<int, int>> body_groups;  // (group, slot) by body, groups ascending
  std::vector<Vector3d> x;                     // right-hand side, then dlambda, per group
  std::vector<Vector3d> dx;                    // W J^T dlambda per body
  std::vector<double> lam;                     // feasible contact multipliers (active set)
  std::vector<int> contact_start, contact_order;  // candidates by edge
  BlockEnvelopeLdlt ldlt;
  // The first group whose rows changed since the last factorization (an active-set round
  // switches a few contacts: rows before the first of them keep their factor), and the
  // regularization scale of the last full assembly.
  int dirty_from{0};
  double scale{0};
  int stretch_group[2]{-1, -1};                // S_{k-1} and S_k
  int clamp_group{-1}, clamp2_group{-1}, cpos_group{-1}, crot_group{-1};
};

ScratchHolder::ScratchHolder() : p_(std::make_unique<DirectWorkspace>()) {}
ScratchHolder::~ScratchHolder() = default;
ScratchHolder::ScratchHolder(const ScratchHolder&) : p_(std::make_unique<DirectWorkspace>()) {}
ScratchHolder& ScratchHolder::operator=(const ScratchHolder&) { return *this; }
ScratchHolder::ScratchHolder(ScratchHolder&&) noexcept = default;
ScratchHolder& ScratchHolder::operator=(ScratchHolder&&) noexcept = default;

void PrepareDirect(const DloModel& model, DloState* s) {
  DirectWorkspace& ws = s->scratch.get();
  const int n = model.num_segments();
  // Capacity for every candidate the scene can produce (the contact list reserves its own once
  // per scene), so no solve allocates in steady state.
  const int max_groups = 2 * n + 3 + static_cast<int>(s->contacts.capacity());
  if (static_cast<int>(ws.groups.capacity()) < max_groups) {
    ws.groups.reserve(max_groups);
    ws.rows.reserve(3 * max_groups);
    ws.body_groups.reserve(3 * max_groups);
    ws.first.reserve(max_groups);
    ws.x.reserve(max_groups);
    ws.contact_order.reserve(s->contacts.capacity());
    ws.contact_rows.reserve(s->contacts.capacity());
    ws.lam.reserve(max_groups);
    ws.ldlt.Reserve(max_groups, kEnvelopeWidth);
  }
  ws.contact_start.assign(n + 1, 0);
  for (const auto& ct : s->contacts) ++ws.contact_start[ct.edge + 1];
  for (int j = 0; j < n; ++j) ws.contact_start[j + 1] += ws.contact_start[j];
  ws.contact_order.resize(s->contacts.size());
  ws.contact_rows.resize(s->contacts.size());
  ws.body_fill.assign(n, 0);
  for (size_t i = 0; i < s->contacts.size(); ++i) {
    const int e = s->contacts[i].edge;
    ws.contact_order[ws.contact_start[e] + ws.body_fill[e]++] = static_cast<int>(i);
  }
}

namespace {

// Body ids: node i -> i, frame j -> n + 1 + j, gripper rotation -> 2 n + 1.
struct Bodies {
  int n;
  int Frame(int j) const { return n + 1 + j; }
  int Gripper() const { return 2 * n + 1; }
  int Count() const { return 2 * n + 2; }
};

double InverseMass(const Bodies& b, const SubstepContext& ctx, const DloState& s, int id) {
  if (id <= b.n) return s.w[id];
  if (id < b.Gripper()) return 4.0 * s.wq[id - b.n - 1];  // 1 / I from the quaternion mass 4 I
  return 4.0 * ctx.wq_grip;
}

// Builds the rows of the substep in chain order (so the system is banded).
void BuildRows(const SubstepContext& ctx, DloState* s, DirectWorkspace* ws) {
  const DloModel& m = *ctx.model;
  const Constants& c = *ctx.c;
  const int n = c.n, k = m.grasp_node(), kf = m.grasp_frame();
  const Bodies B{n};
  const double h = c.h, h2 = h * h;
  ws->rows.clear();
  ws->groups.clear();
  ws->dirty_from = 0;
  ws->stretch_group[0] = ws->stretch_group[1] = -1;
  ws->clamp_group = ws->clamp2_group = ws->cpos_group = ws->crot_group = -1;
  auto mobile = [&](int id) { return InverseMass(B, ctx, *s, id) > 0.0; };
  // Material damping (Kelvin-Voigt, stress eta E dstrain/dt) as XPBD damping: gamma = eta / h.
  const double material_gamma = m.options().material_damping / h;
  // Adds the three rows C_i with gradient blocks G on the given bodies; returns the group.
  auto add3 = [&](const int* ids, const Matrix3d* G, int nb, const Vector3d& C,
                  const Vector3d& compliance, double gamma, const Vector3d& dC, Vector3d* lambda,
                  const double* scalar = nullptr) {
    bool any = false;
    for (int b = 0; b < nb; ++b) any = any || mobile(ids[b]);
    if (!any) return -1;
    Group& g = ws->groups.emplace_back();
    g.row0 = static_cast<int>(ws->rows.size());
    g.nb = nb;
    g.contact = -1;
    g.contact_nb = 0;
    for (int b = 0; b < nb; ++b) {
      g.body[b] = ids[b];
      g.scalar[b] = scalar ? scalar[b] : 0.0;
      if (g.scalar[b] == 0.0) g.G[b] = G[b];
    }
    for (int i = 0; i < 3; ++i) {
      Row r;
      r.compliance = compliance[i] / (1 + gamma);
      r.rhs = -(C[i] + compliance[i] * (*lambda)[i] + gamma * dC[i]) / (1 + gamma);
      r.lambda = &(*lambda)[i];
      ws->rows.push_back(r);
    }
    return static_cast<int>(ws->groups.size()) - 1;
  };

  auto gripper_block = [&]() {
    if (!ctx.grip) return;
    if (ctx.coupled) {
      const double K = m.options().coupling_stiffness;
      const double ac = 1.0 / (K * h2), gc = m.options().coupling_damping / (K * h);
      const int ids[1] = {k};
      const Matrix3d G[1] = {Matrix3d::Identity()};
      const double scalar[1] = {1.0};
      ws->cpos_group = add3(ids, G, 1, s->p_WN[k] - ctx.p_d, Vector3d::Constant(ac), gc,
                            (s->p_WN[k] - ctx.p_d) - (s->x_prev[k] - ctx.p_d_prev), &s->lambda_c,
                            scalar);
    }
    if (ctx.rot_coupled) {
      const double K = m.options().coupling_rot_stiffness;
      const double ar = 1.0 / (4 * K * h2), gr = m.options().coupling_rot_damping / (K * h);
      const Quaterniond rel = Positive(ctx.q_d_frame.conjugate() * s->q_grip);
      const Quaterniond relp = Positive(ctx.q_d_frame_prev.conjugate() * s->q_grip_prev);
      const int ids[1] = {B.Gripper()};
      const Matrix3d G[1] = {RelativeJacobian(ctx.q_d_frame, rel)};
      ws->crot_group = add3(ids, G, 1, rel.vec(), Vector3d::Constant(ar), gr, rel.vec() - relp.vec(),
                          &s->lambda_cr);
    }
    // Clamp: bend-twist between the gripper and edge kf over half an edge; with an interior
    // grasp the edge before the grasp node is clamped the same way (symmetric halves).
    auto clamp = [&](int frame, Vector3d* lambda) {
      const Quaterniond omega = Positive(s->q_grip.conjugate() * s->q[frame]);
      const Matrix3d J = RelativeJacobian(s->q_grip, omega);
      const int ids[2] = {B.Gripper(), B.Frame(frame)};
      const Matrix3d G[2] = {-J, J};
      const double gamma = c.alpha_b.minCoeff() > 0 ? material_gamma : 0.0;
      const Vector3d dC = gamma > 0 ? Vector3d(omega.vec() - Positive(s->q_grip_prev.conjugate() * s->q_prev[frame]).vec())
                                    : Vector3d::Zero();
      return add3(ids, G, 2, omega.vec(), 0.5 * c.alpha_b, gamma, dC, lambda);
    };
    ws->clamp_group = clamp(kf, &s->lambda_cb);
    if (InteriorGrasp(m)) ws->clamp2_group = clamp(k - 1, &s->lambda_cb2);
  };

  // Every contact candidate of edge j is a group (at a node or, `at_node` false, between
  // them); only the active ones are coupled to their bodies (the active-set rounds of
  // ProjectDirect switch them in place).
  auto contacts = [&](int j, const Vector3d& d3, bool at_node) {
    for (int ci = ws->contact_start[j]; ci < ws->contact_start[j + 1]; ++ci) {
      const int idx = ws->contact_order[ci];
      SimContact& ct = s->contacts[idx];
      if (AtNode(ct) != at_node) continue;
      const double wa = s->w[j] * (1 - ct.s), wb = s->w[j + 1] * ct.s;
      if (wa + wb <= 0) continue;
      const Vector3d x = (1 - ct.s) * s->p_WN[j] + ct.s * s->p_WN[j + 1];
      const double C = ct.n_W.dot(x - ct.p_WY) - m.radius();
      Group& g = ws->groups.emplace_back();
      g.row0 = static_cast<int>(ws->rows.size());
      g.contact = idx;
      ContactRows& cr = ws->contact_rows[idx];
      // At a node the other node's gradient is zero: leaving it out keeps the group off that
      // node's rows (a narrower band).
      cr.nodes = at_node ? 1 : 2;
      g.body[0] = at_node && ct.s == 1.0 ? j + 1 : j;
      g.body[1] = j + 1;
      g.body[cr.nodes] = B.Frame(j);
      g.scalar[0] = g.scalar[1] = g.scalar[2] = 0.0;
      // Rolling: the stick rows hold the surface point (a = -r n off the centre line), which
      // the section's turn about the axis d3 moves by (dtheta . d3) d3 x a:
      // d C_t / d theta = (t . (d3 x a)) d3.
      const bool roll = m.rolling() && s->wq[j] > 0;
      g.contact_nb = cr.nodes + (roll ? 1 : 0);
      const Vector3d d3_cross_a = d3.cross(-m.radius() * ct.n_W);
      const Vector3d shift = roll ? SurfaceShift(*s, ct, m.radius()) : Vector3d::Zero();
      const Vector3d dirs[3] = {ct.n_W, ct.t1, ct.t2};
      cr.compliance = ContactCompliance(m, c, ct);
      for (int i = 0; i < 3; ++i) {
        cr.gap[i] = i == 0 ? C : dirs[i].dot(x + shift - ct.anchor);
        if (at_node) {
          cr.grad[0][i] = dirs[i];
        } else {
          cr.grad[0][i] = (1 - ct.s) * dirs[i];
          cr.grad[1][i] = ct.s * dirs[i];
        }
        cr.grad[cr.nodes][i] = roll && i > 0 ? Vector3d(dirs[i].dot(d3_cross_a) * d3) : Vector3d::Zero();
        ws->rows.push_back(Row{0.0, 0.0, i == 0 ? &ct.lambda_n : &ct.lambda_t[i - 1]});
      }
      SetContactMode(ct.active, ct.stick, cr, &g, &ws->rows[g.row0]);
    }
  };

  // Per edge: the contacts at its node before its stretch (they share the node and the frame
  // with the rows before: the band stays narrow), those between its nodes after it.
  for (int j = 0; j < n; ++j) {
    if (k != n && j == kf) gripper_block();
    const Vector3d d3 = D3(s->q[j]);  // Edge j's director (stretch-shear, rolling contacts).
    contacts(j, d3, true);
    {
      // Stretch-shear: C = (x_b - x_a) / l - d3(q_j); d d3 = dtheta x d3.
      const Vector3d C = (s->p_WN[j + 1] - s->p_WN[j]) / c.l - d3;
      const int ids[3] = {j, j + 1, B.Frame(j)};
      const Matrix3d G[3] = {-Matrix3d::Identity() / c.l, Matrix3d::Identity() / c.l, Skew(d3)};
      const double scalar[3] = {-1.0 / c.l, 1.0 / c.l, 0.0};
      const double gamma = c.alpha_s > 0 ? material_gamma : 0.0;
      const Vector3d dC = gamma > 0 ? Vector3d(C - ((s->x_prev[j + 1] - s->x_prev[j]) / c.l - D3(s->q_prev[j])))
                                    : Vector3d::Zero();
      const int row = add3(ids, G, 3, C, Vector3d::Constant(c.alpha_s), gamma, dC, &s->lambda_s[j], scalar);
      if (j == k - 1) ws->stretch_group[0] = row;
      if (j == k) ws->stretch_group[1] = row;
    }
    contacts(j, d3, false);
    // With an interior grasp the two edges at the grasp node bend against the gripper instead.
    if (j + 1 < n && !(ctx.grip && InteriorGrasp(m) && j == k - 1)) {
      const Quaterniond omega = s->q[j].conjugate() * s->q[j + 1];
      const Vector3d C = BendTwist(omega, s->rest_darboux[j]);
      const Matrix3d J = RelativeJacobian(s->q[j], omega);
      const int ids[2] = {B.Frame(j), B.Frame(j + 1)};
      const Matrix3d G[2] = {-J, J};
      const double gamma = c.alpha_b.minCoeff() > 0 ? material_gamma : 0.0;
      const Vector3d dC = gamma > 0 ? Vector3d(C - BendTwist(s->q_prev[j].conjugate() * s->q_prev[j + 1], s->rest_darboux[j]))
                                    : Vector3d::Zero();
      add3(ids, G, 2, C, c.alpha_b, gamma, dC, &s->lambda_b[j]);
    }
    if (k == n && j == n - 1) gripper_block();
  }
}

// a += w G_p G_q^T for two gradient blocks on one body (either a multiple of I or a full
// block; block3.h: Eigen's product stored w G_p and read it back across the stores). A
// multiple of I drops only exact zero terms: the numbers are those of the full product.
void AddBlock(double w, const Group& P, int bp, const Group& Q, int bq, Matrix3d* a) {
  const double sp = P.scalar[bp], sq = Q.scalar[bq];
  if (sp != 0.0 && sq != 0.0) {
    a->diagonal().array() += w * sp * sq;
    return;
  }
  if (sp != 0.0 || sq != 0.0) {
    // (w s I) G^T or (w G) (s I)^T.
    const Matrix3d& full = sp != 0.0 ? Q.G[bq] : P.G[bp];
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) {
        (*a)(r, c) += sp != 0.0 ? (w * sp) * full(c, r) : (w * full(r, c)) * sq;
      }
    }
    return;
  }
  AccumulateProductTransposed<1>(P.G[bp].data(), w, Q.G[bq].data(), a->data());
}

// acc += G^T v for a gradient block (a multiple of I or full).
void AddTransposedTimes(const Group& g, int b, const Vector3d& v, Vector3d* acc) {
  if (g.scalar[b] != 0.0) {
    const double sc = g.scalar[b];
    Store2(acc->data(), Load2(acc->data()) + Packet2{sc * v[0], sc * v[1]});
    (*acc)[2] += sc * v[2];
  } else {
    AccumulateTransposedMatrixVector<1>(g.G[b].data(), v.data(), acc->data());
  }
}

// Assembles J W J^T + compliance on the envelope of the rows, factors it and solves for dlambda.
bool Solve(const SubstepContext& ctx, const DloState& s, DirectWorkspace* ws) {
  const Bodies B{ctx.c->n};
  const int nbodies = B.Count();
  const int ngroups = static_cast<int>(ws->groups.size());
  ws->body_start.assign(nbodies + 1, 0);
  for (const Group& g : ws->groups) {
    for (int b = 0; b < g.nb; ++b) ++ws->body_start[g.body[b] + 1];
  }
  for (int b = 0; b < nbodies; ++b) ws->body_start[b + 1] += ws->body_start[b];
  ws->body_groups.resize(ws->body_start[nbodies]);
  ws->body_fill.assign(nbodies, 0);
  for (int gi = 0; gi < ngroups; ++gi) {
    const Group& g = ws->groups[gi];
    for (int b = 0; b < g.nb; ++b) {
      const int id = g.body[b];
      ws->body_groups[ws->body_start[id] + ws->body_fill[id]++] = {gi, b};
    }
  }
  // Envelope: a block row reaches back to the first group sharing one of its bodies.
  ws->first.resize(ngroups);
  for (int gi = 0; gi < ngroups; ++gi) {
    const Group& g = ws->groups[gi];
    int f = gi;
    for (int b = 0; b < g.nb; ++b) f = std::min(f, ws->body_groups[ws->body_start[g.body[b]]].first);
    ws->first[gi] = f;
  }
  BlockEnvelopeLdlt& A = ws->ldlt;
  const int from = std::min(ws->dirty_from, ngroups);
  A.ResetFrom(ws->first, from);
  for (int id = 0; id < nbodies; ++id) {
    const double w = InverseMass(B, ctx, s, id);
    if (w == 0.0) continue;
    const int begin = ws->body_start[id], end = ws->body_start[id + 1];
    for (int p = begin; p < end; ++p) {
      const auto [gp, bp] = ws->body_groups[p];
      if (gp < from) continue;  // Block row kept (with its factor).
      const Group& P = ws->groups[gp];
      for (int q = begin; q <= p; ++q) {
        const auto [gq, bq] = ws->body_groups[q];
        AddBlock(w, P, bp, ws->groups[gq], bq, &A.At(gp, gq));
      }
    }
  }
  ws->x.resize(ngroups);
  if (from == 0) {
    ws->scale = 0;
    for (int gi = 0; gi < ngroups; ++gi) ws->scale = std::max(ws->scale, A.At(gi, gi).diagonal().maxCoeff());
  }
  for (int gi = 0; gi < ngroups; ++gi) {
    // A row without mobility along its gradient (e.g. axial stretch of an edge between two held
    // nodes) gets a tiny compliance instead of a zero pivot.
    for (int i = 0; i < 3; ++i) {
      const Row& r = ws->rows[3 * gi + i];
      if (gi >= from) A.At(gi, gi)(i, i) += r.compliance + 1e-12 * ws->scale;
      ws->x[gi][i] = r.rhs;
    }
  }
  const bool factored = A.Factor(from);
  ws->dirty_from = factored ? ngroups : 0;
  if (!factored) return false;
  A.Solve(&ws->x);
  return true;
}

// dx = W J^T dlambda per body (W applied, so dx is the correction of the body's coordinates).
void BodyCorrections(const SubstepContext& ctx, const DloState& s, DirectWorkspace* ws) {
  const Bodies B{ctx.c->n};
  ws->dx.assign(B.Count(), Vector3d::Zero());
  for (size_t gi = 0; gi < ws->groups.size(); ++gi) {
    const Group& g = ws->groups[gi];
    for (int b = 0; b < g.nb; ++b) AddTransposedTimes(g, b, ws->x[gi], &ws->dx[g.body[b]]);
  }
  for (int id = 0; id < B.Count(); ++id) ws->dx[id] *= InverseMass(B, ctx, s, id);
}

// Group gi's rows were switched: the next solve factors from it on.
void MarkDirty(int gi, DirectWorkspace* ws) { ws->dirty_from = std::min(ws->dirty_from, gi); }

// Contact multiplier after the solve (total over the substep's Newton steps): lambda + dlambda
// for a coupled contact, 0 for a decoupled one.
double Multiplier(const DirectWorkspace& ws, int gi) {
  const Group& g = ws.groups[gi];
  return g.nb > 0 ? *ws.rows[g.row0].lambda + ws.x[gi][0] : 0.0;
}

// Engages every decoupled candidate the solved step pushes into its object, sticking where its
// point was at the substep start; @returns whether any.
bool EngagePenetrating(const SubstepContext& ctx, DloState* s, DirectWorkspace* ws) {
  bool any = false;
  for (size_t gi = 0; gi < ws->groups.size(); ++gi) {
    Group& g = ws->groups[gi];
    Row* r = &ws->rows[g.row0];
    if (g.contact < 0 || g.nb > 0) continue;
    ContactRows& cr = ws->contact_rows[g.contact];
    double gap = cr.gap[0];
    for (int b = 0; b < cr.nodes; ++b) gap += cr.grad[b][0].dot(ws->dx[g.body[b]]);
    if (gap >= -kEngageTolerance) continue;
    SimContact& ct = s->contacts[g.contact];
    // A contact that slipped in this substep slides on (else release and engage could cycle).
    ct.stick = !ct.slipped && ctx.model->position_friction();
    ct.anchor = ct.x0;
    const Vector3d x = (1 - ct.s) * s->p_WN[ct.edge] + ct.s * s->p_WN[ct.edge + 1];
    const Vector3d shift = g.contact_nb > cr.nodes ? SurfaceShift(*s, ct, ctx.model->radius()) : Vector3d::Zero();
    cr.gap[1] = ct.t1.dot(x + shift - ct.anchor);
    cr.gap[2] = ct.t2.dot(x + shift - ct.anchor);
    SetContactMode(true, ct.stick, cr, &g, r);
    MarkDirty(static_cast<int>(gi), ws);
    any = true;
  }
  return any;
}

// Lets every sticking contact whose tangential force left the static cone |f_t| <= mu_s f_n
// slide (its tangential rows decoupled; the velocity pass applies mu_d); @returns whether any.
bool ReleaseSlipping(DloState* s, DirectWorkspace* ws) {
  bool any = false;
  for (size_t gi = 0; gi < ws->groups.size(); ++gi) {
    Group& g = ws->groups[gi];
    Row* r = &ws->rows[g.row0];
    if (g.contact < 0 || g.nb == 0) continue;
    SimContact& ct = s->contacts[g.contact];
    if (!ct.stick) continue;
    const double fn = *r[0].lambda + ws->x[gi][0];
    const double ft = std::hypot(*r[1].lambda + ws->x[gi][1], *r[2].lambda + ws->x[gi][2]);
    if (ft <= ct.mu_s * fn) continue;
    ct.stick = false;
    ct.slipped = true;
    SetContactMode(true, false, ws->contact_rows[g.contact], &g, r);
    MarkDirty(static_cast<int>(gi), ws);
    any = true;
  }
  return any;
}

// Steps the feasible multipliers lam toward the solve's, as far as they stay >= 0, and releases
// the contacts that reach 0 there. @returns true when the whole step was taken (all >= 0).
bool StepTowardSolution(DloState* s, DirectWorkspace* ws) {
  double t = 1.0;
  for (size_t gi = 0; gi < ws->groups.size(); ++gi) {
    if (ws->groups[gi].contact < 0 || ws->groups[gi].nb == 0) continue;
    const double target = Multiplier(*ws, static_cast<int>(gi)), cur = ws->lam[gi];
    if (target < 0) t = std::min(t, cur / (cur - target));
  }
  for (size_t gi = 0; gi < ws->groups.size(); ++gi) {
    Group& g = ws->groups[gi];
    Row& r = ws->rows[g.row0];
    if (g.contact < 0 || g.nb == 0) continue;
    const double target = Multiplier(*ws, static_cast<int>(gi));
    ws->lam[gi] += t * (target - ws->lam[gi]);
    // Only a pulling contact can block the step (a just engaged one starts at 0 and pushes).
    if (target < 0 && ws->lam[gi] <= 1e-12 * (1 + std::abs(target))) {
      ws->lam[gi] = 0;
      SetContactMode(false, false, ws->contact_rows[g.contact], &g, &r);
      MarkDirty(static_cast<int>(gi), ws);
      s->contacts[g.contact].slipped = true;  // Engaged again in this substep, it slides.
    }
  }
  return t >= 1.0;
}

// Every engaged contact whose multiplier would pull lets go: a sticking one first slides (its
// stick rows are what pull it), a sliding one is released; lam becomes the solution clamped at 0,
// a feasible start for the line search. @returns true when nothing pulled.
bool ReleasePulling(DloState* s, DirectWorkspace* ws) {
  bool whole = true;
  for (size_t gi = 0; gi < ws->groups.size(); ++gi) {
    Group& g = ws->groups[gi];
    Row* r = &ws->rows[g.row0];
    if (g.contact < 0 || g.nb == 0) continue;
    const double target = Multiplier(*ws, static_cast<int>(gi));
    ws->lam[gi] = std::max(0.0, target);
    if (target >= 0) continue;
    SimContact& ct = s->contacts[g.contact];
    SetContactMode(ct.stick, false, ws->contact_rows[g.contact], &g, r);
    MarkDirty(static_cast<int>(gi), ws);
    ct.stick = false;
    ct.slipped = true;  // Engaged again in this substep, it slides.
    whole = false;
  }
  return whole;
}

// Stores the settled set in the contacts (the next substep's and frame's warm start) and clamps
// what still pulls (only after kMaxRounds).
void KeepActiveSet(const SubstepContext& ctx, DloState* s, DirectWorkspace* ws) {
  bool clamped = false;
  for (size_t gi = 0; gi < ws->groups.size(); ++gi) {
    const Group& g = ws->groups[gi];
    const Row& r = ws->rows[g.row0];
    if (g.contact < 0) continue;
    s->contacts[g.contact].active = g.nb > 0;
    if (g.nb > 0 && ws->x[gi][0] < -*r.lambda) {
      ws->x[gi][0] = -*r.lambda;
      clamped = true;
    }
  }
  if (clamped) BodyCorrections(ctx, *s, ws);
}

// The contacts as a linear complementarity problem on the linearized step (contact rows are
// linear in the node positions, so the linearization is exact for them), solved by a monotone
// active-set method on the banded system: from feasible multipliers lam >= 0, solve with the
// engaged contacts; if some multiplier would pull, step toward the solution only as far as all
// stay >= 0 and release those that reach 0 (a plain release of every pulling contact cycles on a
// stiff cable: the multipliers of a stiff beam pressed at many points alternate in sign); once
// none pulls, engage every candidate the step pushes into its object and let every sticking
// contact outside its friction cone slide. The first rounds and those after an engagement
// release every pull at once (ReleasePulling: fast, bounded by kReleaseAllRounds since it alone
// can cycle). Warm-started from the last substep's set, one solve is the rule and two when a
// contact engages or slips. After kMaxRounds solves the last one stands with pulling
// multipliers clamped, and *settled turns false (reported).
bool SettleActiveSet(const SubstepContext& ctx, DloState* s, DirectWorkspace* ws, bool* settled) {
  ws->lam.assign(ws->groups.size(), 0.0);
  // Releasing every pull at once is fast but can cycle; it is used for the first rounds and the
  // round after each engagement, kReleaseAllRounds times at most, the monotone line search from
  // the feasible multipliers it leaves otherwise.
  int release_all = kReleaseAllRounds;
  bool engaged_last = true;
  for (int round = 0;; ++round) {
    if (!Solve(ctx, *s, ws)) return false;
    BodyCorrections(ctx, *s, ws);
    const bool pdas = release_all > 0 && engaged_last;
    release_all -= pdas;
    const bool whole = pdas ? ReleasePulling(s, ws) : StepTowardSolution(s, ws);
    engaged_last = pdas && !whole;
    // Friction is settled once the normal set is (a slip only ever releases rows: finite).
    const bool changed = whole && (EngagePenetrating(ctx, s, ws) || ReleaseSlipping(s, ws));
    engaged_last = engaged_last || changed;
    if (whole && !changed) break;
    if (round + 1 == kMaxRounds) {
      *settled = false;
      break;
    }
  }
  KeepActiveSet(ctx, s, ws);
  return true;
}

}  // namespace

bool ProjectDirect(const SubstepContext& ctx, DloState* s, SubstepForces* forces) {
  DirectWorkspace& ws = s->scratch.get();
  const DloModel& m = *ctx.model;
  const Constants& c = *ctx.c;
  const int n = c.n, k = m.grasp_node();
  const Bodies B{n};
  bool settled = true;
  for (int it = 0; it < m.options().iterations; ++it) {
    BuildRows(ctx, s, &ws);
    if (!SettleActiveSet(ctx, s, &ws, &settled)) return false;
    // Damped Newton: far from the constraint manifold (a state set by hand, a teleported
    // device) the linearization is poor, so no body turns by more than kMaxTurn or moves by more
    // than an edge length in one step; near it (every normal step) the factor is 1.
    double worst = 0;
    for (int i = 0; i <= n; ++i) worst = std::max(worst, ws.dx[i].norm() / c.l);
    for (int j = 0; j < n; ++j) {
      worst = std::max(worst, ws.dx[B.Frame(j)].norm() / kMaxTurn);
    }
    worst = std::max(worst, ws.dx[B.Gripper()].norm() / kMaxTurn);
    const double step = worst > 1.0 ? 1.0 / worst : 1.0;
    for (int i = 0; i <= n; ++i) s->p_WN[i] += step * ws.dx[i];
    for (int j = 0; j < n; ++j) {
      if (s->wq[j] == 0.0) continue;
      const Vector3d dtheta = step * ws.dx[B.Frame(j)];
      s->q[j] = Add(s->q[j], Pure(dtheta) * s->q[j], 0.5).normalized();
    }
    if (ctx.wq_grip > 0) {
      const Vector3d dtheta = step * ws.dx[B.Gripper()];
      s->q_grip = Add(s->q_grip, Pure(dtheta) * s->q_grip, 0.5).normalized();
    }
    for (size_t gi = 0; gi < ws.groups.size(); ++gi) {
      for (int i = 0; i < 3; ++i) {
        double* lambda = ws.rows[3 * gi + i].lambda;
        if (lambda) *lambda += step * ws.x[gi][i];
      }
    }
  }
  forces->contacts_settled = settled;

  // Wrenches from the multipliers: generalized force J^T lambda / h^2 on the gripper's bodies.
  const double h2 = c.h * c.h;
  auto on_body = [&](int group, int id) {
    Vector3d f = Vector3d::Zero();
    if (group < 0) return f;
    const Group& g = ws.groups[group];
    for (int b = 0; b < g.nb; ++b) {
      if (g.body[b] != id) continue;
      const Vector3d lambda(*ws.rows[g.row0].lambda, *ws.rows[g.row0 + 1].lambda, *ws.rows[g.row0 + 2].lambda);
      AddTransposedTimes(g, b, lambda, &f);
    }
    return Vector3d(f / h2);
  };
  // Groups keep pointing at the accumulated multipliers, so the last build's are current.
  forces->clamp_force = on_body(ws.stretch_group[0], k) + on_body(ws.stretch_group[1], k);
  forces->clamp_torque = on_body(ws.clamp_group, B.Gripper()) + on_body(ws.clamp2_group, B.Gripper());
  forces->device_force = -on_body(ws.cpos_group, k);
  forces->device_torque = -on_body(ws.crot_group, B.Gripper());
  return true;
}

}  // namespace virep::dlo::internal
