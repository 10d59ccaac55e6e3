#include "common/contact/selection.h"

namespace virep::contact {

ContactSelector::ContactSelector(const world::Scene& scene, const dlo::DloModel& model,
                                 ContactParams params)
    : scene_(scene), model_(model), params_(params) {}

void ContactSelector::Reset() { tracks_.clear(); }

const ContactState& ContactSelector::Update(const std::vector<Eigen::Vector3d>& p_WN) {
  VIREP_THROW_UNLESS(static_cast<int>(p_WN.size()) == model_.num_nodes(),
                     "got " << p_WN.size() << " nodes, model has " << model_.num_nodes());
  proximities_.clear();
  contacts_.clear();
  next_tracks_.clear();
  const double search = model_.radius() + std::max(params_.delta_on, params_.delta_off);
  DetectProximities(scene_, p_WN, search, &proximities_);
  for (const Proximity& p : proximities_) {
    const long key = static_cast<long>(p.object_index) * 100000L + p.segment;
    const auto it = tracks_.find(key);
    const LabelHint* hint = it == tracks_.end() ? nullptr : &it->second;
    // Gap hysteresis: an existing contact survives up to delta_off, a new one needs delta_on.
    const double limit = hint ? params_.delta_off : params_.delta_on;
    if (p.closest.distance - model_.radius() > limit) continue;
    std::optional<SingleContact> c = Classify(scene_, p, p_WN, model_, params_, hint);
    if (!c) continue;
    next_tracks_[key] = LabelHint{c->dlo, c->kind, c->feature, c->cls};
    contacts_.push_back(*c);
  }
  tracks_.swap(next_tracks_);
  state_ = Compose(scene_, contacts_);
  return state_;
}

}  // namespace virep::contact
