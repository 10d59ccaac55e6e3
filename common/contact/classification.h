// Single-contact classification (`contact-states.md` §6.3) with label hysteresis (§6.7).
#pragma once

#include <optional>
#include <vector>

#include "common/contact/contact.h"
#include "common/contact/detection.h"
#include "common/dlo/dlo.h"
#include "common/world/scene.h"

namespace virep::contact {

/// The label a contact track had on the previous sample; biases ambiguous decisions towards
/// keeping it (stable labels by mu, unstable ones need 2 mu to be entered).
struct LabelHint {
  DloFeature dlo{DloFeature::kE};
  FeatureKind kind{FeatureKind::kFace};
  int feature{-1};
  ContactClass cls{ContactClass::kEF};
};

/// Reusable buffers of Classify (sized once per scene, so classification does not allocate).
struct ClassifyScratch {
  std::vector<int> active, covered;
  void Reserve(const world::Scene& scene);
};

/// Classifies one proximity. Returns nullopt when the contact lies only on features internal
/// to a composed object (they never produce contacts).
/// @param p_WN     DLO nodes (world).
/// @param model    DLO model (radius, grasp: the gripped end never yields a V contact).
/// @param previous The track's label on the previous sample, or null.
/// Pure function; safe to call concurrently.
std::optional<SingleContact> Classify(const world::Scene& scene, const Proximity& proximity,
                                      const std::vector<Eigen::Vector3d>& p_WN,
                                      const dlo::DloModel& model, const ContactParams& params,
                                      const LabelHint* previous, ClassifyScratch* scratch);
/// As above with buffers of its own (allocates; for tests and one-off queries).
std::optional<SingleContact> Classify(const world::Scene& scene, const Proximity& proximity,
                                      const std::vector<Eigen::Vector3d>& p_WN,
                                      const dlo::DloModel& model, const ContactParams& params,
                                      const LabelHint* previous);

}  // namespace virep::contact
