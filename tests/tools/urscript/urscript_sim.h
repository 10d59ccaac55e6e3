// A simulated Universal Robots controller for the URScript subset that common/program emits:
// it parses a generated (or hand-edited) .script file and runs it against the simulated cell
// (common/exec/cell.h) with the controller's timing: a 125 Hz cycle (CB3, get_steptime() =
// 0.008 s) of 8 one-millisecond physics ticks, threads scheduled once per cycle until they
// consume time (sync, speedl, movel, stopl, join), speedl/stopl as acceleration-limited tool
// velocities, movel as a trapezoidal straight line arriving at rest, get_tcp_force() as the
// wrist sensor's reading in base axes. Test infrastructure: it proves what the generated file
// means (its outcome per skill equals the executor's run of the IR), it is not a UR controller.
//
// The subset: def/thread/end, if/elif/else, while, return, local/global, assignment, run/join,
// halt; numbers, True/False, strings, lists, p[...] poses, indexing; + - * / comparisons and/or/
// not; builtins pose_trans, pose_inv, get_actual_tcp_pose, get_tcp_force, point_dist, norm,
// speedl, stopl, movel (a=, v=), sync, sleep, get_steptime, textmsg, popup (title=, error=,
// blocking=), str_cat, cos, sin, atan2, sqrt, d2r. Anything else is an error naming the line.
#pragma once

#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/exec/cell.h"

namespace virep::testing {

struct UrOptions {
  double cycle{0.008};      ///< s, the controller cycle (CB3: 125 Hz).
  double max_time{600.0};   ///< s of simulated time, then the run stops as timed out.
  long max_statements{50'000'000};  ///< A bound on work (a runaway loop without sync).
};

/// The calls of the main program whose first argument is the string "step ..." (one skill;
/// a transfer makes one call per waypoint).
struct UrStepCall {
  std::string name;       ///< "step 3 LayDown"
  std::string function;   ///< vr_guarded, vr_turn, vr_transfer
  double started{0.0}, ended{0.0};  ///< s, simulated
  bool returned{false};   ///< It returned (false: the program halted or stopped in it).
  bool result{false};     ///< Its return value when it returned a boolean.
  std::string state;      ///< The cell's selected contact state when it returned.
};

struct UrRun {
  bool completed{false};  ///< The main def returned.
  bool halted{false};     ///< `halt` ran (an abort of the program).
  bool timed_out{false};
  std::vector<std::string> messages;  ///< textmsg and popup text, in order.
  std::vector<UrStepCall> steps;
  double time{0.0};
};

/// Parses and runs `script` on `cell`. @returns InvalidArgument for a parse or run-time error
/// (unknown name, wrong arguments, a type error), naming the line.
Result<UrRun> RunUrscript(const std::string& script, exec::SimCell* cell, const UrOptions& options = {});

}  // namespace virep::testing
