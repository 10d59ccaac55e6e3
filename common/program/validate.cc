#include "common/program/validate.h"

#include <cmath>
#include <cstdio>

#include "common/program/emit.h"

namespace virep::program {

namespace {

std::string Mm(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.1f, %.1f, %.1f] mm", 1000 * p.x(), 1000 * p.y(), 1000 * p.z());
  return buf;
}

std::string Num(double v, const char* unit) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g %s", v, unit);
  return buf;
}

void CheckPosition(const std::string& where, const Eigen::Vector3d& p, const CellLimits& cell,
                   std::vector<std::string>* out) {
  if ((p.array() < cell.workspace.lo.array()).any() || (p.array() > cell.workspace.hi.array()).any()) {
    out->push_back(where + " at " + Mm(p) + " is outside the workspace of " + cell.name + " (" +
                   Mm(cell.workspace.lo) + " to " + Mm(cell.workspace.hi) + ")");
  }
  if (cell.base && cell.reach > 0 && (p - *cell.base).norm() > cell.reach) {
    out->push_back(where + " at " + Mm(p) + " is " + Num((p - *cell.base).norm(), "m") + " from the robot base, beyond its reach of " +
                   Num(cell.reach, "m"));
  }
}

void CheckGuarded(const std::string& where, const Step& s, const CellLimits& cell, std::vector<std::string>* out) {
  if (!(s.detect.threshold > 0)) out->push_back(where + ": a guarded move without a force threshold");
  if (!(s.max_travel > 0)) out->push_back(where + ": a guarded move without a maximum travel");
  if (s.max_travel > cell.max_travel) {
    out->push_back(where + ": max_travel " + Num(s.max_travel, "m") + " above the cell's " + Num(cell.max_travel, "m"));
  }
  if (!(s.timeout > 0)) {
    out->push_back(where + ": a guarded move without a timeout");
  } else if (s.timeout < s.max_travel / s.speed) {
    out->push_back(where + ": timeout " + Num(s.timeout, "s") + " shorter than its travel takes (" +
                   Num(s.max_travel / s.speed, "s") + ")");
  }
  if (s.speed > cell.max_speed_contact) {
    out->push_back(where + ": speed " + Num(s.speed, "m/s") + " above the cap for moves in or near contact (" +
                   Num(cell.max_speed_contact, "m/s") + ")");
  }
  // Where the search may end: from the approach pose, the whole travel.
  CheckPosition(where + ": the end of its search", (s.approach * internal::SearchRelative(s)).translation(), cell, out);
}

}  // namespace

CellLimits CellOfWorkspace(const geometry::Aabb& workspace) {
  CellLimits c;
  c.workspace = workspace;
  return c;
}

std::vector<std::string> CheckForRelease(const Program& program, const CellLimits& cell) {
  std::vector<std::string> out;
  if (Status s = ValidateProgram(program); !s.ok()) out.push_back(s.message());
  if (program.steps.empty()) out.push_back("the program has no steps");
  for (const Step& s : program.steps) {
    const std::string where = "step " + std::to_string(s.index) + " (" + s.skill + ")";
    if (!s.valid) out.push_back(where + " is marked invalid: " + s.note);
    CheckPosition(where + ": its goal", s.goal.translation(), cell, &out);
    CheckPosition(where + ": its approach", s.approach.translation(), cell, &out);
    for (size_t i = 0; i < s.waypoints.size(); ++i) {
      CheckPosition(where + ": waypoint " + std::to_string(i), s.waypoints[i].translation(), cell, &out);
    }
    if (internal::Guarded(s)) {
      CheckGuarded(where, s, cell, &out);
    } else if (s.speed > cell.max_speed_free) {
      out.push_back(where + ": speed " + Num(s.speed, "m/s") + " above the cap for free motion (" +
                    Num(cell.max_speed_free, "m/s") + ")");
    }
  }
  return out;
}

}  // namespace virep::program
