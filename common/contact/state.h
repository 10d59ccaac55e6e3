// Typed contact states: the value the pipeline compares, stores in runs and transitions.
// Strings ("V/F,1 & E/F,5") exist only at the edges (CLI, JSON, archive): Render() and
// ParseState() convert, and ParseState reports what is wrong.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/base/status.h"
#include "common/contact/contact.h"

namespace virep::contact {

/// Obstacle feature id not known (a state parsed from a string carries no feature ids).
inline constexpr int kUnknownFeature = -1;

/// The identity of one single contact: class, object, DLO feature and obstacle feature.
struct ContactKey {
  ContactClass cls{ContactClass::kEF};
  int object_id{0};
  DloFeature dlo{DloFeature::kE};  ///< kV0/kV1 for V classes (kV0 when parsed: end unknown).
  int feature{kUnknownFeature};    ///< Face, edge or vertex id in the object's B-rep.

  FeatureKind kind() const;
  /// "V/F,7".
  std::string Label() const;
  static ContactKey Of(const SingleContact& c) { return {c.cls, c.object_id, c.dlo, c.feature}; }
  friend bool operator==(const ContactKey&, const ContactKey&) = default;
};

/// The obstacle feature kind of a class (V/F and E/F: face, ...).
FeatureKind KindOf(ContactClass cls);

/// Canonical order (architecture.md §4.3): V contacts first, then object id, then F < E < V,
/// then class (E/E-1 < E/E-2), then feature id and DLO end (which strings do not show).
bool CanonicalLess(const ContactKey& a, const ContactKey& b);

/// A composite contact state: a canonically ordered multiset of single contacts; empty is N.
class CompositeState {
 public:
  CompositeState() = default;
  /// Sorts `items` canonically.
  explicit CompositeState(std::vector<ContactKey> items);

  const std::vector<ContactKey>& items() const { return items_; }
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  /// True if every contact is stable (N is stable).
  bool stable() const;
  /// The canonical string; "N" when empty.
  std::string ToString() const;
  /// The same state with feature ids and DLO ends forgotten (what a string can carry).
  CompositeState WithoutFeatures() const;
  friend bool operator==(const CompositeState&, const CompositeState&) = default;

 private:
  std::vector<ContactKey> items_;
};

/// Parses a state string. Accepts the canonical order and any other order (the result is
/// canonical). @returns InvalidArgument naming the offending item.
Result<CompositeState> ParseState(std::string_view text);

/// Renders a contact list (already in canonical order) without building a CompositeState.
std::string RenderState(const std::vector<ContactKey>& items);

}  // namespace virep::contact
