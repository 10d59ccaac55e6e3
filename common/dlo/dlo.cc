#include "common/dlo/dlo.h"

#include <cmath>

namespace virep::dlo {

Result<DloModel> DloModel::FromSpec(const world::DloSpec& spec) {
  DloModel m;
  if (spec.model == "elastic") {
    return Status::InvalidArgument(
        "dlo.model \"elastic\" is not simulated by this version; use \"rigid\"");
  }
  m.kind_ = DloKind::kRigid;
  m.length_ = spec.length;
  m.radius_ = spec.radius;
  m.grasp_ = spec.grasp;
  m.num_segments_ = spec.segments;
  m.mass_ = spec.density * M_PI * spec.radius * spec.radius * spec.length;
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
}  // namespace

DloState MakeInitialState(const DloModel& model, const geometry::Pose& X_WG) {
  DloState state;
  state.p_WN.resize(model.num_nodes());
  state.X_WG = X_WG;
  PlaceRigid(model, X_WG, &state);
  return state;
}

void Step(const DloModel& model, const StepInput& input, DloState* state) {
  VIREP_THROW_UNLESS(state != nullptr);
  VIREP_THROW_UNLESS(input.X_WD.matrix().allFinite(), "device pose is not finite");
  VIREP_THROW_UNLESS(input.dt > 0 && std::isfinite(input.dt), "dt=" << input.dt);
  VIREP_THROW_UNLESS(static_cast<int>(state->p_WN.size()) == model.num_nodes(),
                     "state has " << state->p_WN.size() << " nodes, model " << model.num_nodes());
  state->time += input.dt;
  state->X_WG = input.X_WD;
  state->gripped = input.grip;
  if (input.grip) PlaceRigid(model, input.X_WD, state);
}

}  // namespace virep::dlo
