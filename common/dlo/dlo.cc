#include "common/dlo/dlo.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/dlo/internal/rod.h"

namespace virep::dlo {

Result<DloModel> DloModel::FromSpec(const world::DloSpec& spec, const ElasticOptions& options) {
  VIREP_RETURN_IF_ERROR(world::ValidateDloSpec(spec));
  DloModel m;
  m.kind_ = spec.model == "elastic" ? DloKind::kElastic : DloKind::kRigid;
  m.length_ = spec.length;
  m.radius_ = spec.radius;
  m.grasp_ = spec.grasp;
  m.num_segments_ = spec.segments;
  m.density_ = spec.density;
  m.youngs_ = spec.youngs_modulus;
  m.shear_ = spec.youngs_modulus / (2.0 * (1.0 + spec.poisson));
  m.mass_ = spec.density * M_PI * spec.radius * spec.radius * spec.length;
  m.options_ = options;
  // Settings given in the scene override the caller's defaults.
  if (spec.solver == "direct") m.options_.solver = RodSolver::kDirect;
  if (spec.solver == "gauss-seidel") m.options_.solver = RodSolver::kGaussSeidel;
  if (spec.substeps > 0) m.options_.substeps = spec.substeps;
  if (spec.iterations > 0) m.options_.iterations = spec.iterations;
  if (spec.damping >= 0) m.options_.damping = spec.damping;
  if (spec.inextensible) m.options_.inextensible = true;
  if (spec.proxy.has_value()) m.options_.rigid_proxy = *spec.proxy;
  if (m.kind_ == DloKind::kElastic && spec.segments < 2) {
    return Status::InvalidArgument("an elastic DLO needs segments >= 2");
  }
  if (m.simulated()) {
    if (m.options_.substeps < 1 || m.options_.iterations < 1) {
      return Status::InvalidArgument("elastic solver needs substeps >= 1 and iterations >= 1");
    }
    // The gripper holds the node nearest to the grasp arc length and the frame of its edge.
    m.grasp_node_ = static_cast<int>(std::lround(spec.grasp / m.segment_length()));
    m.grasp_frame_ = m.grasp_node_ == spec.segments ? spec.segments - 1 : m.grasp_node_;
    for (int p : options.pinned_nodes) {
      if (p < 0 || p > spec.segments || p == m.grasp_node_) {
        return Status::InvalidArgument("pinned node " + std::to_string(p) + " is not a free node");
      }
    }
  }
  return m;
}

namespace {
void PlaceRigid(const DloModel& model, const geometry::Pose& X_WG, DloState* state) {
  // The gripper frame equals the DLO frame at arc length grasp; the DLO lies along local +x.
  for (int i = 0; i < model.num_nodes(); ++i) {
    const Eigen::Vector3d p_GN(model.NodeArcLength(i) - model.grasp(), 0.0, 0.0);
    state->p_WN[i] = X_WG * p_GN;
  }
}

// Weight and moment of a rigid RLO held at rest (what it exerts on the gripper).
Wrench RigidWrench(const DloModel& model, const DloState& state, const Eigen::Vector3d& gravity) {
  Wrench w;
  const Eigen::Vector3d com = 0.5 * (state.p_WN.front() + state.p_WN.back());
  w.force = model.mass() * gravity;
  w.torque = (com - state.X_WG.translation()).cross(w.force);
  return w;
}
}  // namespace

DloState MakeInitialState(const DloModel& model, const geometry::Pose& X_WG) {
  DloState state;
  state.p_WN.resize(model.num_nodes());
  state.X_WG = X_WG;
  state.X_WD_last = X_WG;
  PlaceRigid(model, X_WG, &state);
  if (model.simulated()) internal::InitElastic(model, X_WG, &state);
  return state;
}

StepOutput Step(const DloModel& model, const StepInput& input, DloState* state) {
  VIREP_THROW_UNLESS(state != nullptr);
  VIREP_THROW_UNLESS(input.dt > 0 && std::isfinite(input.dt), "dt=" << input.dt);
  VIREP_THROW_UNLESS(static_cast<int>(state->p_WN.size()) == model.num_nodes(),
                     "state has " << state->p_WN.size() << " nodes, model " << model.num_nodes());
  VIREP_THROW_UNLESS(input.scene != nullptr, "StepInput.scene is required");
  if (model.simulated()) return internal::StepElastic(model, input, state);
  // One policy for every model: a non-finite device pose never reaches the state; the last
  // accepted pose is held.
  StepOutput out;
  out.input_rejected = !input.X_WD.matrix().allFinite();
  const geometry::Pose& X_WD = out.input_rejected ? state->X_WD_last : input.X_WD;
  state->X_WD_last = X_WD;
  state->time += input.dt;
  state->X_WG = X_WD;
  state->gripped = input.grip;
  if (input.grip) PlaceRigid(model, X_WD, state);
  out.clamp = RigidWrench(model, *state, input.scene->gravity());
  out.device = out.clamp;
  return out;
}

Eigen::Vector3d ContactPushDirection(const DloState& state) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0;
  for (const auto& ct : state.contacts) {
    if (!(ct.lambda_n > 0)) continue;
    sum += ct.lambda_n * ct.n_W;
    total += ct.lambda_n;
  }
  // Pushes that cancel (a cable pinched between two faces) leave no direction.
  if (!(total > 0) || !sum.allFinite() || sum.norm() <= 1e-6 * total) return Eigen::Vector3d::Zero();
  return sum.normalized();
}

namespace {

// Compliance (m/N) along n at the grasp of the cable between arc position u_c (a contact at
// x_c, u = edge + s) and the grasp node, pinned at the contact; each piece of an edge by
// Simpson's rule (its moment is linear along it, so the rule is exact).
double PathCompliance(const DloModel& m, const DloState& s, double u_c, const Eigen::Vector3d& x_c,
                      const Eigen::Vector3d& n) {
  if (m.kind() == DloKind::kRigid) return 0.0;
  const double r2 = m.radius() * m.radius();
  const double EI = m.youngs_modulus() * M_PI * r2 * r2 / 4, GJ = m.shear_modulus() * M_PI * r2 * r2 / 2;
  const double axial = m.options().inextensible ? 0.0 : 1.0 / (m.youngs_modulus() * M_PI * r2);
  const double lo = std::min(u_c, double(m.grasp_node())), hi = std::max(u_c, double(m.grasp_node()));
  double c = 0;
  for (int e = static_cast<int>(lo); e < hi && e < m.num_segments(); ++e) {
    const double s0 = std::max(lo - e, 0.0), s1 = std::min(hi - e, 1.0);
    const Eigen::Vector3d a = s.p_WN[e], d = s.p_WN[e + 1] - a;
    const double len = d.norm() * (s1 - s0);
    if (!(len > 0)) continue;
    const Eigen::Vector3d t = d.normalized();
    const auto density = [&](double u) {
      const Eigen::Vector3d M = (a + u * d - x_c).cross(n);
      const double twist = M.dot(t);
      return (M.squaredNorm() - twist * twist) / EI + twist * twist / GJ;
    };
    c += len / 6 * (density(s0) + 4 * density(0.5 * (s0 + s1)) + density(s1));
    c += len * n.dot(t) * n.dot(t) * axial;
  }
  return c;
}

}  // namespace

double HeldStiffness(const DloModel& model, const DloState& state, const Eigen::Vector3d& axis) {
  const ElasticOptions& o = model.options();
  if (model.kind() == DloKind::kRigid && !o.rigid_proxy) return state.contacts.empty() ? 0.0 : o.coupling_stiffness;
  if (!axis.allFinite() || std::abs(axis.norm() - 1) > 1e-6) return 0.0;
  // The nearest pushing contact on each side of the grasp, by arc position.
  const int k = model.grasp_node();
  const SimContact* side[2] = {nullptr, nullptr};
  double u_side[2] = {-1.0, model.num_segments() + 1.0};
  for (const auto& ct : state.contacts) {
    if (!(ct.lambda_n > 0)) continue;
    const double u = ct.edge + ct.s;
    if (u <= k && u > u_side[0]) side[0] = &ct, u_side[0] = u;
    if (u >= k && u < u_side[1]) side[1] = &ct, u_side[1] = u;
  }
  if (side[0] == side[1]) side[1] = nullptr;  // A contact at the grasp counts once.
  double k_env = 0;
  for (int i = 0; i < 2; ++i) {
    if (side[i] == nullptr) continue;
    const SimContact& ct = *side[i];
    const Eigen::Vector3d x_c = (1 - ct.s) * state.p_WN[ct.edge] + ct.s * state.p_WN[ct.edge + 1];
    double c = PathCompliance(model, state, u_side[i], x_c, axis);
    const double k_contact = internal::ContactStiffness(model, ct);  // The spring the solver uses.
    if (k_contact > 0) c += 1.0 / k_contact;
    if (o.coupling && o.coupling_rotation && o.coupling_rot_stiffness > 0) {
      c += (state.p_WN[k] - x_c).cross(axis).squaredNorm() / o.coupling_rot_stiffness;
    }
    k_env += c > 0 ? 1.0 / c : std::numeric_limits<double>::infinity();
  }
  if (k_env == 0) return 0.0;
  return 1.0 / (1.0 / o.coupling_stiffness + 1.0 / k_env);
}

Wrench PayloadCompensated(const geometry::Pose& X_WG, const Wrench& w, double mass, const Eigen::Vector3d& com_G,
                          const Eigen::Vector3d& gravity) {
  const Eigen::Matrix3d R = X_WG.linear();
  const Eigen::Vector3d Fp = mass * gravity;
  return {R.transpose() * (w.force - Fp), R.transpose() * (w.torque - (R * com_G).cross(Fp))};
}

}  // namespace virep::dlo

namespace virep::dlo {

ElasticOptions CouplingFor(const HapticDevice& device, ElasticOptions base) {
  constexpr double kGripperMass = 0.01;  // kg
  base.gripper_mass = kGripperMass;
  base.coupling_stiffness = device.max_stiffness;
  // Critically damped gripper on the coupling, and never less than passivity asks.
  base.coupling_damping = std::max(2.0 * std::sqrt(device.max_stiffness * kGripperMass),
                                   device.max_stiffness * device.period / 2 - device.physical_damping);
  base.coupling_rotation = device.renders_torque;
  if (device.renders_torque) {
    base.coupling_rot_stiffness = device.max_rot_stiffness;
    const double inertia = kGripperMass * 0.04 * 0.04 / 6.0;  // as the solver's gripper cube
    base.coupling_rot_damping = 2.0 * std::sqrt(device.max_rot_stiffness * inertia);
  }
  base.max_force = device.max_force;
  return base;
}

}  // namespace virep::dlo
