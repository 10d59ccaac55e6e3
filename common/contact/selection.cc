#include "common/contact/selection.h"

#include <algorithm>

namespace virep::contact {

namespace {
// Buffers are reserved for this many contacts per DLO segment (plus a few), enough for a cable
// draped over several objects; a denser contact set grows them once.
constexpr int kReservedContactsPerSegment = 4;
constexpr int kReservedExtraContacts = 16;
}  // namespace

ContactSelector::ContactSelector(const world::Scene& scene, const dlo::DloModel& model,
                                 ContactParams params)
    : scene_(scene), model_(model), params_(params) {
  const size_t n = static_cast<size_t>(model.num_segments()) * kReservedContactsPerSegment +
                   kReservedExtraContacts;
  tracks_.reserve(n);
  next_tracks_.reserve(n);
  proximities_.reserve(n);
  state_.contacts.reserve(n);
  compose_.Reserve(n);
  candidates_.reserve(std::min<size_t>(scene.objects().size(), 64));
  classify_scratch_.Reserve(scene);
}

void ContactSelector::Reset() { tracks_.clear(); }

const LabelHint* ContactSelector::FindTrack(long key) const {
  const auto it = std::lower_bound(tracks_.begin(), tracks_.end(), key,
                                   [](const Track& t, long k) { return t.first < k; });
  return it != tracks_.end() && it->first == key ? &it->second : nullptr;
}

const ContactState& ContactSelector::Update(const std::vector<Eigen::Vector3d>& p_WN) {
  VIREP_THROW_UNLESS(static_cast<int>(p_WN.size()) == model_.num_nodes(),
                     "got " << p_WN.size() << " nodes, model has " << model_.num_nodes());
  proximities_.clear();
  state_.contacts.clear();
  next_tracks_.clear();
  const double search = model_.radius() + std::max(params_.delta_on, params_.delta_off);
  DetectProximities(scene_, p_WN, search, &proximities_, &candidates_);
  for (const Proximity& p : proximities_) {
    const long key = static_cast<long>(p.object_index) * (model_.num_segments() + 1L) + p.segment;
    const LabelHint* hint = FindTrack(key);
    // Gap hysteresis: an existing contact survives up to delta_off, a new one needs delta_on.
    const double limit = hint ? params_.delta_off : params_.delta_on;
    if (p.closest.distance - model_.radius() > limit) continue;
    std::optional<SingleContact> c =
        Classify(scene_, p, p_WN, model_, params_, hint, &classify_scratch_);
    if (!c) continue;
    next_tracks_.push_back({key, LabelHint{c->dlo, c->kind, c->feature, c->cls}});
    state_.contacts.push_back(*c);
  }
  // Keys are unique and come in segment order for each object: usually sorted already.
  const auto by_key = [](const Track& a, const Track& b) { return a.first < b.first; };
  if (!std::is_sorted(next_tracks_.begin(), next_tracks_.end(), by_key)) {
    std::sort(next_tracks_.begin(), next_tracks_.end(), by_key);
  }
  tracks_.swap(next_tracks_);
  ComposeInPlace(scene_, &state_.contacts, &compose_);
  return state_;
}

}  // namespace virep::contact
