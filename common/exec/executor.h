// The paper's on-line phase in simulation: a skill program runs on a position-controlled robot
// whose gripper holds the scene's DLO (the same physics and contact selection as teaching, the
// commanded tool pose as the device pose), with a simulated wrist F/T sensor: the wrench the
// DLO and gripper exert on the flange, payload-compensated, plus a residual bias and white
// noise, read through a moving average. Each skill is run the way the emitted robot code runs
// it (common/program/emit.h): tare, tool-relative search, the rule of its `detect`, stop,
// retract and retry, abort. Success is judged from the geometry the sensor never sees: the
// selected contact state after each skill equals the expected one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/exec/feature.h"
#include "common/program/program.h"
#include "common/teach/demonstration.h"
#include "common/teach/session.h"
#include "common/world/scene.h"

namespace virep::exec {

/// A wrist F/T sensor after commissioning (payload identified, offsets tared): SI units.
struct SensorModel {
  double force_noise{0.01};    ///< N, standard deviation per axis and sample.
  double torque_noise{0.001};  ///< N m.
  double force_bias{0.05};     ///< N, residual offset per axis, uniform in +-, fixed per run.
  double torque_bias{0.005};   ///< N m.
  int average{8};              ///< Samples in the moving average the detection reads.
};

/// The teaching physics with a robot's wrist instead of a haptic coupling: a position-controlled
/// arm with a gripper is stiff in rotation (the haptic coupling's 2 N m/rad would let the held
/// DLO turn away from every contact) and, through the fingers holding the cable, 5 kN/m in
/// translation. A 20 kN/m wrist overshoots a detected contact into a 7 N side load that jams
/// the next search by friction (found when the contact solver became consistent, issue 10).
teach::SessionOptions RobotSessionOptions();

struct ExecOptions {
  teach::SessionOptions session{RobotSessionOptions()};  ///< Physics and contact parameters.
  SensorModel sensor;
  std::uint64_t seed{1};          ///< Sensor bias and noise.
  double acceleration{0.5};       ///< m/s^2 (the emitted code's a = 0.5).
  double stop_deceleration{2.0};  ///< m/s^2 after a detection (stopl(2.0)).
  double settle{0.05};            ///< s at rest before a tare and before a state is judged.
  /// s at rest after the scene opens: the DLO comes to rest in the gripper (an elastic cable
  /// lying on a block still moves after 50 ms, which a tare would take for a transition).
  double initial_settle{1.0};
  double max_time{600.0};         ///< s of simulated time for the whole program.
};

enum class Outcome { kOk, kNotDetected, kWrongState, kUnexpectedContact, kTimeLimit, kSkipped };
const char* ToString(Outcome outcome);

struct SkillReport {
  int step{0};
  std::string skill;
  std::string expected;  ///< The step's to_state.
  std::string reached;   ///< The selected state after the skill (judged from the geometry).
  bool detected{false};  ///< The transition was seen in the F/T signal (transfers: arrived).
  /// False for a release with no load to lose (below the threshold at its start): the move went
  /// the demonstrated release travel, unsensed (detected is then true).
  bool sensed{true};
  int attempts{0};
  double travel{0.0};    ///< m travelled in the last attempt (before stopping).
  double time{0.0};      ///< s the step took, retries included.
  double signal{0.0};    ///< S when detected (or its maximum), N.
  double needed{0.0};    ///< What the rule needed, N.
  double peak_force{0.0};  ///< Largest |F| read during the step, N.
  /// Guarded moves that detected (not turns, not unsensed): L(a,b,c,d) fitted to S over the
  /// travel of the detecting attempt, and whether its signs are the rule's.
  FeatureFit feature;
  bool feature_signs{false};
  Outcome outcome{Outcome::kSkipped};
};

struct ExecResult {
  std::vector<SkillReport> skills;
  bool success{false};
  std::string final_state;
  std::string expected_final;
  std::string failure;  ///< The first failure in words; empty on success.
  double time{0.0};     ///< s simulated.
  long undone{0};       ///< Frames the DLO solver undid (a result built on them says so).
};

/// Runs `program` on `scene`. @returns InvalidArgument for a program that fails
/// ValidateProgram or an unusable scene / options.
Result<ExecResult> Execute(const world::Scene& scene, const program::Program& program, const ExecOptions& options);

/// The naive baseline: replays the demonstration's device poses at their times on `scene`;
/// success when the final selected state is `expected_final`.
Result<ExecResult> ReplayPoses(const world::Scene& scene, const teach::Demonstration& demo,
                               const std::string& expected_final, const ExecOptions& options);

/// Objects moved as a cell would be set up again: each composed object (or single object)
/// shifted horizontally (perpendicular to gravity) by up to `shift` per axis and turned about
/// the vertical through its centre by up to `turn`, uniformly, from `seed`.
struct Perturbation {
  std::uint64_t seed{0};
  double shift{0.005};  ///< m
  double turn{0.05235987755982988};  ///< rad (3 degrees)
};
Result<world::Scene> Perturb(const world::Scene& scene, const Perturbation& p);

}  // namespace virep::exec
