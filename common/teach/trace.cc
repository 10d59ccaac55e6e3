#include "common/teach/trace.h"

#include <algorithm>

#include "common/base/check.h"

namespace virep::teach {

DemoTrace::DemoTrace(const TraceLimits& limits) : limits_(limits) {
  t_.reserve(limits.max_samples);
  p_.reserve(limits.max_samples);
  q_.reserve(limits.max_samples);
  if (limits.keep_clamp) clamp_.reserve(limits.max_samples);
  runs_.reserve(limits.max_runs);
  pool_.reserve(limits.max_run_contacts);
}

void DemoTrace::Clear() {
  t_.clear();
  p_.clear();
  q_.clear();
  clamp_.clear();
  runs_.clear();
  pool_.clear();
}

bool DemoTrace::Append(double t, const geometry::Pose& X_WG, const dlo::Wrench& clamp,
                       const contact::ContactState& state) {
  if (size() >= limits_.max_samples) return false;
  const long k = size();
  const int n = static_cast<int>(state.contacts.size());
  bool continues = false;
  if (!runs_.empty() && runs_.back().count == n) {
    const RawRun& r = runs_.back();
    continues = std::equal(state.contacts.begin(), state.contacts.end(), pool_.begin() + r.contacts_begin,
                           [](const contact::SingleContact& a, const contact::SingleContact& b) {
                             return contact::ContactKey::Of(a) == contact::ContactKey::Of(b);
                           });
  }
  if (!continues) {
    if (static_cast<long>(runs_.size()) >= limits_.max_runs ||
        static_cast<long>(pool_.size()) + 2L * n > limits_.max_run_contacts) {
      return false;
    }
    runs_.push_back(RawRun{k, k, static_cast<long>(pool_.size()), n, state.stable()});
    pool_.insert(pool_.end(), state.contacts.begin(), state.contacts.end());  // First sample.
    pool_.insert(pool_.end(), state.contacts.begin(), state.contacts.end());  // Last sample.
  } else {
    RawRun& r = runs_.back();
    r.last = k;
    std::copy(state.contacts.begin(), state.contacts.end(), pool_.begin() + r.contacts_begin + n);
  }
  t_.push_back(t);
  p_.push_back(X_WG.translation());
  q_.push_back(Eigen::Quaterniond(X_WG.linear()));
  if (limits_.keep_clamp) clamp_.push_back(clamp);
  return true;
}

geometry::Pose DemoTrace::X_WG(long k) const {
  geometry::Pose X = geometry::Pose::Identity();
  X.linear() = q_[k].toRotationMatrix();
  X.translation() = p_[k];
  return X;
}

std::span<const contact::SingleContact> DemoTrace::ContactsAt(long k) const {
  const auto it = std::upper_bound(runs_.begin(), runs_.end(), k,
                                   [](long x, const RawRun& r) { return x < r.first; });
  VIREP_THROW_UNLESS(it != runs_.begin(), "sample " << k << " is not in the trace");
  const RawRun& r = *(it - 1);
  VIREP_THROW_UNLESS(k == r.first || k == r.last, "sample " << k << " is not a raw-run boundary");
  const long begin = r.contacts_begin + (k == r.first ? 0 : r.count);
  return {pool_.data() + begin, static_cast<size_t>(r.count)};
}

const contact::SingleContact* DemoTrace::ContactOn(long k, int object_id) const {
  for (const contact::SingleContact& c : ContactsAt(k)) {
    if (c.object_id == object_id) return &c;
  }
  return nullptr;
}

contact::CompositeState DemoTrace::RunState(size_t i) const {
  const RawRun& r = runs_.at(i);
  std::vector<contact::ContactKey> keys;
  for (int j = 0; j < r.count; ++j) keys.push_back(contact::ContactKey::Of(pool_[r.contacts_begin + j]));
  return contact::CompositeState(std::move(keys));
}

}  // namespace virep::teach
