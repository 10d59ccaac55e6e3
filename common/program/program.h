// The vendor-neutral skill-program IR: everything a robot back-end needs, plus provenance.
//
// Format "virep-program/1" (JSON codec in common/io/analysis_json.cc). Units SI; directions
// are unit vectors; poses are gripper (tool) poses X_WG in the scene's world frame W. Feature
// frames F are attached to the obstacle feature a skill acts on: z = contact normal (object
// to DLO), x = edge direction for edges (else the face's first edge), y = z × x. Storing
// directions in F as well as W keeps a program valid when the cell is re-placed.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/base/status.h"
#include "common/geometry/pose.h"

namespace virep::program {

inline constexpr const char* kFormat = "virep-program/1";
inline constexpr const char* kGeneratorName = "virep";
inline constexpr const char* kGeneratorVersion = "0.1.0";

/// An obstacle feature: object id and B-rep feature.
struct FeatureRef {
  int object_id{0};
  std::string kind;  ///< "face", "edge" or "vertex".
  int id{-1};
  bool operator==(const FeatureRef&) const = default;
};

/// How the transition is detected in the F/T signal (`contact-states.md` §5):
/// S = alpha^T w with w = (F, M / ell) in the tool frame, abscissa = travelled distance.
struct DetectSpec {
  std::array<double, 6> alpha{0, 0, 1, 0, 0, 0};
  double lever_length{0.2};     ///< ell (m).
  std::string shape{"kink"};    ///< "kink" (slope change), "step" (level change), "none" (a free move).
  double threshold{2.0};        ///< N: "rise": S above it; "unload": the least change that counts.
  /// How the transition shows in S with the sensor tared at the start of the move: "rise" (a
  /// contact comes: S > threshold), "unload" (a contact goes: the untared, payload-compensated
  /// load along alpha has dropped by kUnloadFraction and by at least threshold), "turn" (a
  /// LayDown/LiftUp: the DLO turns about where it touches, which changes the contact's class,
  /// not its force; done when the demonstrated turn is complete, stopped as a failure when the
  /// force change exceeds kSupervisionFactor x threshold), "none" (a transfer; an unexpected
  /// contact stops it).
  std::string rule{"rise"};
  std::string source{"geometric"};  ///< What alpha was derived from.
  /// "unload": m the move goes on along M after the detection, so the DLO is clear of the
  /// surface it left: kReleaseClearance for a rigid DLO; for an elastic one also the travel
  /// its contact stayed on in the demonstration after the load was gone (a propped cable tip
  /// stays down until the gripper has lifted by the cable's sag).
  double release_travel{0.002};
  /// "rise": m the move goes on after S first exceeds the threshold to confirm it: still
  /// rising by half the threshold, a contact; level, the friction of contacts the DLO slides
  /// on (tared away, the search goes on). 0: no confirmation (rigid DLOs: a stiff contact
  /// loads by newtons per millimetre).
  double confirm_travel{0.0};
};

/// S = alpha . (F, M / lever_length) of a tool-frame reading.
inline double DetectSignal(const DetectSpec& d, const Eigen::Vector3d& F, const Eigen::Vector3d& M) {
  double s = 0;
  for (int i = 0; i < 3; ++i) s += d.alpha[i] * F[i] + d.alpha[3 + i] * M[i] / d.lever_length;
  return s;
}

/// Waypoints per TransferTo at most (a controller's program size is limited).
inline constexpr size_t kMaxWaypoints = 200;

/// "turn": the force change that stops a turn, as a multiple of its threshold.
inline constexpr double kSupervisionFactor = 5.0;
/// "turn": rad turned beyond the demonstrated transition, which lies just inside the new state
/// (a contact's class changes at an angle, theta_n), when a program does not say
/// (Step::turn_margin): twice the label hysteresis mu. Measured: without it the demonstrated
/// end (8 degrees off the face, theta_n 10) is left on V/F by a face turned 3 degrees the other
/// way.
inline constexpr double kTurnMargin = 4.0 * M_PI / 180.0;
/// rad: the largest turn margin a program may ask for (a margin is a few degrees; more is a turn).
inline constexpr double kMaxTurnMargin = 10.0 * M_PI / 180.0;

/// "turn": N the contact force must reach before the turn's end is adapted to the face normal
/// it points along: half the threshold, and at least a force whose direction an 8 ms average of
/// 0.01 N noise tells to about 2 degrees (a soft cable pushes its end with a hundredth of a
/// newton: its direction says nothing about the face).
inline double TurnAdaptForce(const DetectSpec& d) { return std::max(0.5 * d.threshold, 0.1); }

/// s: a guarded move reads no transition while it accelerates (v^2 / 2a of travel) nor for
/// this long after (the gripper on its mount and the sensor's moving average settle: measured
/// 0.05 N for 30 ms at 0.5 m/s^2 with a 0.1 kg gripper).
inline constexpr double kRampSettle = 0.05;

/// "unload": the share of the load along alpha at the start of the move that must be gone.
inline constexpr double kUnloadFraction = 0.8;
/// "unload": a release is sensed when the change it must see, kUnloadFraction of the load at
/// its start, is at least twice the threshold (the payload compensation of a bent cable leaves
/// residuals of that size); otherwise the move goes its release_travel unsensed.
inline bool UnloadSensed(double load, double threshold) { return kUnloadFraction * load >= 2.0 * threshold; }

/// m: after an unload is detected the move goes on at least this far along M, so the DLO is
/// clear of the surface it left (twice the contact-release distance delta_off), not just
/// touching it (DetectSpec::release_travel).
inline constexpr double kReleaseClearance = 0.002;

/// What to do when a skill does not reach its expected state.
struct FailureRoutine {
  std::string on_no_transition{"retract_and_retry"};  ///< After max_travel without a change.
  std::string on_unexpected_state{"stop_and_report"};
  double retract_distance{0.02};  ///< m, along -direction.
  int retries{1};
  std::string then{"abort"};
};

/// One program step: a skill call with its parameters.
struct Step {
  int index{0};
  std::string skill;  ///< TransferTo, EstablishContact, ReleaseContact, LayDown, ...
  std::string from_state;
  std::optional<std::string> via_state;
  std::string to_state;      ///< Expected state after the skill.
  long demo_sample{-1};      ///< Sample index of the demonstrated transition.
  double demo_time{0.0};     ///< s
  geometry::Pose goal{geometry::Pose::Identity()};      ///< TransferTo: goal; else the
                                                        ///< demonstrated pose at the transition.
  geometry::Pose approach{geometry::Pose::Identity()};  ///< Pose to start the skill from.
  /// TransferTo: the demonstrated free-space path before the goal, simplified (the poses a
  /// transfer passes through, in order; a straight line may cut through an obstacle).
  std::vector<geometry::Pose> waypoints;
  bool has_direction{false};
  Eigen::Vector3d direction_W{Eigen::Vector3d::Zero()};  ///< Motion direction M (world).
  Eigen::Vector3d direction_F{Eigen::Vector3d::Zero()};  ///< M in the feature frame.
  bool has_rotation{false};
  Eigen::Vector3d rotation_axis_W{Eigen::Vector3d::UnitZ()};  ///< For LayDown/LiftUp (unit).
  double rotation_angle{0.0};                                 ///< rad
  /// m of travel along M over which the turn was made (as demonstrated; informative).
  double rotation_travel{0.0};
  /// The point the turn is about, in the tool frame: where the DLO touched when the turn began
  /// (a LayDown turns a DLO about its touching end). Zero: the TCP.
  Eigen::Vector3d rotation_pivot_T{Eigen::Vector3d::Zero()};
  /// rad the turn goes on beyond the demonstrated transition, into the new state: as far as the
  /// demonstration turned on while it stayed in that state (within SkillParams' bounds).
  double turn_margin{kTurnMargin};
  std::optional<FeatureRef> frame_feature;       ///< Feature that defines frame F.
  geometry::Pose X_WF{geometry::Pose::Identity()};  ///< Feature frame (at the contact point).
  std::array<double, 4> orientation_F{1, 0, 0, 0};  ///< Gripper orientation in F, [w,x,y,z].
  double speed{0.02};        ///< m/s
  double max_travel{0.04};   ///< m
  /// s; the guarded move gives up after this long (0: none given, e.g. a program written before
  /// timeouts existed; such a program cannot be released).
  double timeout{0.0};
  std::vector<FeatureRef> features;  ///< Features involved (before and after).
  DetectSpec detect;
  FailureRoutine on_fail;
  bool valid{true};
  std::string note;  ///< Validation remarks (inserted intermediate, split, invalid).
};

/// m an unsensed release moves along M: its release travel, and at least the distance its
/// failure routine would retract anyway (a demonstrated few mm are not enough when the part
/// that held the DLO stands a few mm elsewhere).
inline double UnsensedReleaseTravel(const Step& s) {
  return std::min(s.max_travel, std::max(s.detect.release_travel, s.on_fail.retract_distance));
}

/// Where a program came from.
struct Provenance {
  std::string scene_name;
  std::string scene_sha256;
  std::string demonstration;  ///< File name or archive id.
  std::string demonstration_sha256;
  long samples{0};
  std::string generator{kGeneratorName};
  std::string generator_version{kGeneratorVersion};
  std::map<std::string, double> parameters;  ///< Pipeline parameters, SI.
};

/// The DLO the program is for.
struct DloInfo {
  std::string model{"rigid"};
  double length{0.2};
  double radius{0.004};
  double grasp{0.2};
};

struct Program {
  std::string name;
  Provenance provenance;
  DloInfo dlo;
  std::vector<Step> steps;
};

/// Checks the IR's invariants: unit directions, finite poses, positive speeds and travels,
/// known skill names, consecutive indices.
/// @returns InvalidArgument naming the step and field.
Status ValidateProgram(const Program& program);

/// The skill names the IR knows.
const std::vector<std::string>& KnownSkills();

}  // namespace virep::program
