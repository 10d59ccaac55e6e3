// Robot code from the skill-program IR (robot-programs-and-ecosystem.md §2-4): Universal Robots
// URScript, ABB RAPID (SearchL on a contact input, or the Force Control option), KUKA KRL
// (interrupt-guarded LIN with BRAKE/RESUME) and the neutral JSON IR.
//
// Shape of every target: a versioned skill library (one routine per construct: transfer,
// guarded move with its failure routine) plus a short generated main program with one call per
// skill and literal parameters. Every file starts with a header (program id and version, scene
// hash, demonstration, generator and skill-library version, target controller version, frames,
// units). Output is deterministic: fixed decimals, stable order, no dates.
//
// The detection rule every target implements (and the simulated executor, common/exec): the
// sensor is zeroed at the start of a guarded move; S = alpha . (F, M / lever_length) in the
// tool frame; the transition is detected when S rises above `threshold` (alpha is signed so
// that the expected change is positive). The search end is internal::SearchRelative from the
// pose where the move starts; the orientation is interpolated along the path. An "unload"
// move goes on by kReleaseClearance after its detection. No detection within max_travel or
// timeout: retract along -M by retract_distance and retry (retries times), then abort with the
// step's name and a clear status.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/base/status.h"
#include "common/program/program.h"

namespace virep::program {

enum class Target { kUrscript, kRapid, kRapidFc, kKrl, kJson };

/// "urscript", "rapid", "rapid-fc", "krl", "json". @returns InvalidArgument naming the choices.
Result<Target> ParseTarget(std::string_view name);
const char* TargetName(Target target);
/// The controller version the code is written for when none is given.
const char* DefaultControllerVersion(Target target);

/// Which program version the code is generated from (written into every header).
struct ExportInfo {
  std::string program;        ///< Archive program id, or the IR file's name.
  int version{0};             ///< 0: not from an archive.
  std::string demonstration;  ///< Archive demonstration id or file.
  std::string controller_version;  ///< Empty: DefaultControllerVersion.
};

struct CodeFile {
  std::string name;  ///< Suggested file name (no directories).
  std::string text;
};

struct Artifact {
  Target target{Target::kJson};
  std::string controller_version;
  std::string skill_lib_version;
  std::vector<CodeFile> files;  ///< The main program first, then the skill library (if separate).
  /// All files in one text, each after a "file: NAME" line in the target's comment syntax.
  std::string Joined() const;
};

inline constexpr const char* kSkillLibraryVersion = "1.1.0";

/// Generates the target's code. The JSON target needs the IR text (`ir_json`, as written by
/// io::ProgramToJson) since the core does not format JSON; the others ignore it.
/// @returns InvalidArgument if the program fails ValidateProgram, or naming the
///          step if a step is marked invalid or a guarded move lacks a force threshold or a
///          timeout (no force code without supervision).
Result<Artifact> Emit(const Program& program, Target target, const ExportInfo& info,
                      const std::string& ir_json = "");

namespace internal {
/// Fixed-point text with `decimals` digits, "-0" normalised to "0".
std::string Fixed(double v, int decimals);
/// The header lines (without comment markers).
std::vector<std::string> HeaderLines(const Program& program, Target target, const ExportInfo& info,
                                     const std::string& controller);
/// "step 3: LayDown  V/F,4 -> E/F,4  (demonstrated at t = 4.977 s)": the comment before each call.
std::string StepComment(const Step& s);
/// A program-wide identifier: letters, digits and '_' only.
std::string Identifier(const ExportInfo& info);
std::string EmitUrscript(const Program& program, const std::vector<std::string>& header, const std::string& name);
std::vector<CodeFile> EmitRapid(const Program& program, const std::vector<std::string>& header,
                                const std::string& name, bool force_control);
std::vector<CodeFile> EmitKrl(const Program& program, const std::vector<std::string>& header, const std::string& name);
/// The search motion of a guarded step as a pose relative to the tool frame (end = start *
/// relative), in the tool frame of the step's approach pose: max_travel along M; for a turning
/// skill (rule "turn"), TurnRelative(step, 1): the demonstrated turn and its margin about the
/// axis through its pivot (where the DLO touched; the touching end stays put while the body
/// turns).
/// Every target moves relative to the tool this way: a straight line between start and end,
/// the orientation interpolated along it.
geometry::Pose SearchRelative(const Step& step);
/// m of tool path over which the turn is made: all of the search (a turn about a pivot moves
/// the tool along the chord of its arc).
double TurnTravel(const Step& step);
/// A "turn" step's motion as a fraction of it: about the pivot, by `fraction` of the
/// demonstrated angle plus the step's turn margin (tool frame of the approach pose).
geometry::Pose TurnRelative(const Step& step, double fraction);
/// A move of `d` m along a guarded step's search direction (tool frame; negative: back).
geometry::Pose AlongSearch(const Step& step, double d);
/// A transfer's poses in order: its waypoints, then its goal.
std::vector<geometry::Pose> WithGoal(const Step& step);
/// m/s^2: the acceleration every skill library moves with (URScript a = 0.5; RAPID and KRL
/// controllers are set up to match).
inline constexpr double kLibraryAcceleration = 0.5;
/// s from the start of a search during which no transition is read: the acceleration to its
/// speed and kRampSettle after (for sensor logic that counts time, not travel).
inline double RampTime(const Step& s) { return s.speed / kLibraryAcceleration + kRampSettle; }
/// m of travel over the same ramp (v^2 / 2a + v kRampSettle).
inline double RampTravel(const Step& s) {
  return 0.5 * s.speed * s.speed / kLibraryAcceleration + s.speed * kRampSettle;
}
/// True for steps that are guarded moves (everything but TransferTo).
inline bool Guarded(const Step& s) { return s.skill != "TransferTo"; }
}  // namespace internal

}  // namespace virep::program
