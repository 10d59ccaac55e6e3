// Contact-state selection over time: one state per sample, using per-contact tracks.
#pragma once

#include <utility>
#include <vector>

#include "common/base/check.h"
#include "common/contact/classification.h"
#include "common/contact/composite.h"
#include "common/contact/detection.h"
#include "common/dlo/dlo.h"
#include "common/world/scene.h"

namespace virep::contact {

/// Turns the DLO shape of each sample into one contact state, with history: a track per
/// (object, segment) contact keeps its gap hysteresis (a contact appears below delta_on and
/// disappears above delta_off) and its label hysteresis (LabelHint).
/// Thread safety: not thread-safe; one selector per session. References scene and model, which
/// must outlive it.
class ContactSelector {
 public:
  VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(ContactSelector)
  ContactSelector(const world::Scene& scene, const dlo::DloModel& model, ContactParams params);

  /// Processes one sample's DLO nodes and returns its selected state (valid until the next call).
  /// Allocation-free once its buffers have grown to the scene's largest contact set (they are
  /// reserved for a few contacts per segment at construction).
  /// @pre p_WN has model.num_nodes() finite points. @throws std::exception otherwise.
  const ContactState& Update(const std::vector<Eigen::Vector3d>& p_WN);

  /// Forgets all tracks (e.g. at the start of a new demonstration).
  void Reset();
  const ContactParams& params() const { return params_; }

 private:
  const world::Scene& scene_;
  const dlo::DloModel& model_;
  ContactParams params_;
  using Track = std::pair<long, LabelHint>;  // (object index, segment) key, last label
  const LabelHint* FindTrack(long key) const;
  std::vector<Track> tracks_;       // sorted by key
  std::vector<Track> next_tracks_;
  std::vector<Proximity> proximities_;
  std::vector<int> candidates_;  // Objects near the DLO (scratch).
  ClassifyScratch classify_scratch_;
  ComposeScratch compose_;
  ContactState state_;
};

}  // namespace virep::contact
