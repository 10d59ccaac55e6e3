// Server-side conversions from the simulation's state to wire messages (force feedback, scene
// frames). Separate from wire.h so clients link no simulation.
#pragma once

#include "common/contact/composite.h"
#include "common/dlo/dlo.h"
#include "proto/wire.h"

namespace virep::proto {

void ForceToWire(std::uint32_t session, const PoseIn& used, std::int64_t tick, const dlo::StepOutput& out,
                 double stiffness, const Eigen::Vector3d& stiffness_axis, bool recording, msg::ForceFeedback* m);

/// Fills a scene frame in place (its sequences keep their capacity between frames).
void FrameToWire(std::uint32_t session, std::int64_t tick, double t, const dlo::DloState& dlo,
                 const contact::ContactState& state, const geometry::Pose& X_WD,
                 const Eigen::Vector3d& force, bool recording, msg::SceneFrame* m);

}  // namespace virep::proto
