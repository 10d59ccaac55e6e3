#include "common/program/program.h"

#include <algorithm>
#include <cmath>

namespace virep::program {

const std::vector<std::string>& KnownSkills() {
  static const std::vector<std::string> kSkills = {
      "TransferTo", "EstablishContact", "ReleaseContact", "LayDown", "LiftUp",
      "MoveToEdge", "DrawOverEdge", "MoveAroundEdge", "PullOffEdge", "SlideAlongEdge",
      "ChangeContact"};
  return kSkills;
}

Status ValidateProgram(const Program& program) {
  const auto& skills = KnownSkills();
  for (size_t i = 0; i < program.steps.size(); ++i) {
    const Step& s = program.steps[i];
    const std::string where = "steps[" + std::to_string(i) + "]";
    if (s.index != static_cast<int>(i)) return Status::InvalidArgument(where + ".index is not " + std::to_string(i));
    if (std::find(skills.begin(), skills.end(), s.skill) == skills.end()) {
      return Status::InvalidArgument(where + ".skill \"" + s.skill + "\" is unknown");
    }
    if (!s.goal.matrix().allFinite() || !s.approach.matrix().allFinite() ||
        !s.X_WF.matrix().allFinite()) {
      return Status::InvalidArgument(where + ": a pose is not finite");
    }
    for (const auto& w : s.waypoints) {
      if (!w.matrix().allFinite()) return Status::InvalidArgument(where + ".waypoints: a pose is not finite");
    }
    if (s.waypoints.size() > kMaxWaypoints) {
      return Status::InvalidArgument(where + ".waypoints: more than " + std::to_string(kMaxWaypoints));
    }
    if (s.has_direction && std::abs(s.direction_W.norm() - 1.0) > 1e-6) {
      return Status::InvalidArgument(where + ".direction is not a unit vector");
    }
    if (s.has_rotation && std::abs(s.rotation_axis_W.norm() - 1.0) > 1e-6) {
      return Status::InvalidArgument(where + ".rotation.axis is not a unit vector");
    }
    if (!(s.speed > 0) || !(s.max_travel > 0) || !std::isfinite(s.speed) ||
        !std::isfinite(s.max_travel)) {
      return Status::InvalidArgument(where + ": speed and max_travel must be > 0");
    }
    if (!(s.rotation_travel >= 0) || s.rotation_travel > s.max_travel) {
      return Status::InvalidArgument(where + ".rotation.travel must be in [0, max_travel]");
    }
    if (!s.rotation_pivot_T.allFinite() || s.rotation_pivot_T.norm() > 100.0) {
      return Status::InvalidArgument(where + ".rotation.pivot_tool must be finite, within 100 m");
    }
    if (!(s.turn_margin >= 0) || s.turn_margin > kMaxTurnMargin) {
      return Status::InvalidArgument(where + ".rotation.margin must be in [0, 10] degrees");
    }
    if (!(s.detect.confirm_travel >= 0) || s.detect.confirm_travel > s.max_travel) {
      return Status::InvalidArgument(where + ".detect.confirm_travel must be in [0, max_travel]");
    }
    if (!(s.detect.release_travel >= 0) || s.detect.release_travel > s.max_travel) {
      return Status::InvalidArgument(where + ".detect.release_travel must be in [0, max_travel]");
    }
    if (s.detect.rule == "turn" && !s.has_rotation) {
      return Status::InvalidArgument(where + ".detect.rule \"turn\" needs a rotation");
    }
    if (!(s.timeout >= 0) || !std::isfinite(s.timeout)) {
      return Status::InvalidArgument(where + ".timeout must be >= 0 s");
    }
  }
  return Status::Ok();
}

}  // namespace virep::program
