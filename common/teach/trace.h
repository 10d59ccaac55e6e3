// What a teaching session keeps of a demonstration for the end-of-demonstration analysis: the
// gripper path per sample and the contacts at the first and last sample of each raw run. All
// buffers are reserved up front; recording never allocates and reports overflow instead.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/contact/composite.h"
#include "common/dlo/dlo.h"
#include "common/geometry/pose.h"

namespace virep::teach {

/// Capacities of a trace (and so of a teaching session). Defaults: ten minutes at 1 kHz.
struct TraceLimits {
  long max_samples{600000};
  long max_runs{20000};          ///< Raw runs (state changes before flicker removal).
  long max_run_contacts{160000}; ///< Contacts stored at raw-run boundaries (2 per contact and run).
  bool keep_clamp{false};        ///< Keep the clamp wrench per sample (archive import needs it).
};

/// A stretch of samples with one selected (typed) state, before flicker removal.
struct RawRun {
  long first{0};
  long last{0};
  long contacts_begin{0};  ///< Index into the contact pool of the first sample's contacts.
  int count{0};            ///< Contacts per snapshot; the last sample's follow the first's.
  bool stable{true};
};

class DemoTrace {
 public:
  explicit DemoTrace(const TraceLimits& limits);

  /// Appends one sample. Returns false (and records nothing) when a capacity is exhausted.
  bool Append(double t, const geometry::Pose& X_WG, const dlo::Wrench& clamp,
              const contact::ContactState& state);
  void Clear();

  long size() const { return static_cast<long>(t_.size()); }
  const TraceLimits& limits() const { return limits_; }
  double t(long k) const { return t_[k]; }
  const Eigen::Vector3d& position(long k) const { return p_[k]; }
  geometry::Pose X_WG(long k) const;
  const std::vector<double>& times() const { return t_; }
  const std::vector<dlo::Wrench>& clamp() const { return clamp_; }
  const std::vector<RawRun>& raw_runs() const { return runs_; }
  /// The contacts of sample k. @pre k is the first or last sample of a raw run.
  /// @throws std::exception otherwise.
  std::span<const contact::SingleContact> ContactsAt(long k) const;
  /// The contact on object `object_id` at boundary sample k, or null.
  const contact::SingleContact* ContactOn(long k, int object_id) const;
  /// The typed state of raw run i (allocates).
  contact::CompositeState RunState(size_t i) const;

 private:
  TraceLimits limits_;
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> p_;
  std::vector<Eigen::Quaterniond> q_;
  std::vector<dlo::Wrench> clamp_;
  std::vector<RawRun> runs_;
  std::vector<contact::SingleContact> pool_;
};

}  // namespace virep::teach
