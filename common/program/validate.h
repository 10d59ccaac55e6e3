// Validation of a program before release (robot-programs-and-ecosystem.md §4, issue 12): the
// limits of the robot cell it will run in. Pure: the cell comes from a file (io) or the scene.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/geometry/convex_polyhedron.h"
#include "common/program/program.h"

namespace virep::program {

/// The robot cell (format "virep-cell/1"), SI, in the scene frame W.
struct CellLimits {
  std::string name{"scene workspace"};
  geometry::Aabb workspace;            ///< Where the tool may go.
  std::optional<Eigen::Vector3d> base;  ///< Robot base; with `reach`, the reachable sphere.
  double reach{0.0};                   ///< m (0: not checked).
  double max_speed_contact{0.05};      ///< m/s for guarded moves (in or near contact).
  double max_speed_free{0.25};         ///< m/s for transfers.
  double max_travel{0.2};              ///< m, longest search of a guarded move.
};

/// The cell of a scene without a cell file: its workspace, the default speed caps, no reach.
CellLimits CellOfWorkspace(const geometry::Aabb& workspace);

/// Every violation of `cell` by `program`, in step order, each naming the step, the field and
/// the limit: a pose outside the workspace or the reach (goal, approach, waypoints and the end
/// of every search), a guarded move without a force threshold, a travel bound or a timeout (or
/// a timeout shorter than its travel takes), a speed above its cap, a step marked invalid.
/// Empty: the program may be released into this cell.
std::vector<std::string> CheckForRelease(const Program& program, const CellLimits& cell);

}  // namespace virep::program
