// Mapping validated transitions to skills with parameters derived from the demonstration, and
// generation of the skill program IR.
#pragma once

#include <string>
#include <vector>

#include "common/contact/composite.h"
#include "common/geometry/pose.h"
#include "common/program/program.h"
#include "common/teach/runs.h"
#include "common/teach/trace.h"
#include "common/teach/transitions.h"
#include "common/world/scene.h"

namespace virep::teach {

/// Parameters of skill derivation. SI units.
struct SkillParams {
  double motion_window{0.008};     ///< Path length (m) before a transition that defines M.
  double approach_distance{0.02};  ///< d_app (m): skills start this far before the contact.
  double transfer_distance{0.01};  ///< N runs moving farther than this get a TransferTo (m).
  double force_threshold{2.0};     ///< F/T detection threshold of a coming contact (N).
  /// Least load change (N) that counts as a contact going (about 5 sigma of an 8 ms average of
  /// a 0.01 N sensor noise).
  double release_threshold{0.02};
  /// Elastic DLOs: a coming contact's threshold is this share of the force the cable carries
  /// at the contact (it buckles along its chord, bends away across it), at least
  /// release_threshold (the noise floor), at most force_threshold.
  double carry_share{0.5};
  /// m: elastic DLOs keeping other contacts confirm a coming contact over this travel
  /// (DetectSpec::confirm_travel).
  double confirm_travel{0.001};
  /// rad: a turn goes on beyond the demonstrated transition as far as the demonstration turned
  /// on in the new state, at least the label hysteresis mu (so the state holds), at most twice
  /// it (kTurnMargin: an elastic cable pressed flat onto a face touches its coplanar neighbours).
  double min_turn_margin{2.0 * M_PI / 180.0};
  double max_turn_margin{program::kTurnMargin};
  /// The robot's wrist sensor: noise standard deviation per axis and sample (N, N m) for the
  /// matched filter of each detection (alpha against the noise covariance).
  double sensor_force_noise{0.01};
  double sensor_torque_noise{0.001};
  double min_speed{0.005};         ///< Guarded-move speed clamp (m/s).
  double max_speed{0.05};
  double settle_time{1.0};         ///< s added to every skill's timeout.
  /// m: a transfer follows the demonstrated free-space path within this distance (the path is
  /// simplified to waypoints).
  double transfer_tolerance{0.005};
};

/// The skill of a transition (`contact-states.md` §4): TransferTo, EstablishContact,
/// ReleaseContact, LayDown, LiftUp, MoveToEdge, DrawOverEdge, MoveAroundEdge, PullOffEdge,
/// SlideAlongEdge, or ChangeContact for a valid change no named skill covers.
std::string SkillFor(const Transition& transition);

/// Builds the program: one step per transition (skill names written back into
/// `transitions`), a TransferTo before the first skill that leaves an N run with motion (never
/// between transitions with no free motion between them) and at the end, and every parameter
/// derived from the trace (motion direction in world and feature frame, orientation, approach
/// and goal poses, speed, maximum travel, features, expected states, detection and failure
/// routine). @pre the trace covers every run index; run boundaries are raw-run boundaries.
program::Program GenerateProgram(const world::Scene& scene, const DemoTrace& trace,
                                 const std::vector<Run>& runs, std::vector<Transition>* transitions,
                                 const SkillParams& params);

}  // namespace virep::teach
