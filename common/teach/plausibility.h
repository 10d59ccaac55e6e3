// Whether device poses are a hand's: inside the scene's workspace, no faster than a hand moves,
// sampled near the haptic rate. Off-line a demonstration that breaks these is refused, naming
// the sample and its line; live, an implausible pose is not used (the last used pose is held,
// counted and flagged), so one glitch or a unit mistake cannot fling the cable or freeze it.
#pragma once

#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/geometry/convex_polyhedron.h"
#include "common/geometry/pose.h"
#include "common/teach/demonstration.h"

namespace virep::teach {

/// SI. A fast human reach peaks near 2-3 m/s and a wrist flick near 10-20 rad/s; haptic devices
/// are slower. Tremor and sensor noise stay far below both at 1 kHz (0.02 mm per sample = 2 cm/s).
struct MotionLimits {
  double max_speed{5.0};            ///< m/s between consecutive used poses
  double max_angular_speed{30.0};   ///< rad/s
  double max_step{0.05};            ///< s; a longer step is a gap (device off or lost): refused
  double min_nominal_step{2.5e-4};  ///< s; steps outside [min, max] nominal are warned about:
  double max_nominal_step{4e-3};    ///< s  the simulation and the time windows depend on the step
  /// Live: a pose refused as too fast is held this long (a glitch comes back within it); if
  /// the device stays away (a stall, a stale pose at the start, a re-grip elsewhere), the used
  /// pose then moves towards it at the catch-up speeds, so the gripper never stays stuck.
  double hold_glitch{0.02};         ///< s
  double catch_up_speed{0.5};       ///< m/s (a brisk hand motion, a tenth of max_speed)
  double catch_up_rate{3.0};        ///< rad/s
};

/// Checks that the limits are positive and ordered. @returns InvalidArgument naming the field.
Status ValidateMotionLimits(const MotionLimits& limits);

/// The pose at most `max_distance` (m) and `max_angle` (rad) from `from` towards `to` (linear in
/// position, slerp in rotation). `wxyz` receives its quaternion: the pose is built from it
/// (PoseFromPositionQuaternion), so a recording of (position, wxyz) replays it exactly.
geometry::Pose StepTowards(const geometry::Pose& from, const geometry::Pose& to, double max_distance,
                           double max_angle, std::array<double, 4>* wxyz);

enum class PoseVerdict { kOk, kNotFinite, kOutsideWorkspace, kTooFast, kTurnsTooFast };
const char* ToString(PoseVerdict v);

/// Judges each pose against the previously used one. Allocation-free; not thread-safe.
class PoseGate {
 public:
  PoseGate(const geometry::Aabb& workspace, const MotionLimits& limits) : workspace_(workspace), limits_(limits) {}

  /// The verdict on device pose X at time t (s). `rate` (optional) receives the speed (m/s or
  /// rad/s) that was too high.
  PoseVerdict Check(double t, const geometry::Pose& X, double* rate = nullptr) const;
  /// Makes (t, X) the reference of the next Check: the pose that was used at t.
  void Use(double t, const geometry::Pose& X);
  void Reset() { has_reference_ = false; }
  bool has_reference() const { return has_reference_; }
  const geometry::Pose& reference() const { return X_ref_; }

 private:
  geometry::Aabb workspace_;
  MotionLimits limits_;
  bool has_reference_{false};
  double t_ref_{0.0};
  geometry::Pose X_ref_{geometry::Pose::Identity()};
};

/// CheckPlausible one sample at a time (for demonstrations read as a stream).
class PlausibilityChecker {
 public:
  /// `source` names the demonstration in messages (may be empty).
  PlausibilityChecker(const geometry::Aabb& workspace, const MotionLimits& limits, std::string source);
  /// The next sample, from source line `line` (or -1). @returns InvalidArgument as CheckPlausible.
  Status Add(const DemoSample& s, long line);
  /// Appends the off-rate warning, if any.
  void Finish(std::vector<std::string>* warnings) const;
  long samples() const { return n_; }

 private:
  std::string Where(long index, double t, long line, bool with_source = true) const;
  PoseGate gate_;
  MotionLimits limits_;
  std::string source_;
  long n_{0};
  double t_prev_{0.0};
  long off_rate_{0};
  long first_off_{0}, first_off_line_{-1};
  double first_off_t_{0.0};
};

/// Checks a whole demonstration (finite, increasing times assumed: CheckDemo): every pose
/// inside `workspace` and within the speed limits, no step longer than max_step.
/// @returns InvalidArgument naming the first offending sample, its line (when known) and time;
///          appends one warning for steps off the nominal rate (count and first line).
Status CheckPlausible(const Demonstration& demo, const geometry::Aabb& workspace, const MotionLimits& limits,
                      std::vector<std::string>* warnings);

}  // namespace virep::teach
