// Composite contact states: per-object merging and the canonical order.
#pragma once

#include <string>
#include <vector>

#include "common/contact/contact.h"
#include "common/contact/state.h"
#include "common/world/scene.h"

namespace virep::contact {

/// The set of single contacts at one instant, merged and in canonical order, with their
/// geometry (contact points, normals, segments).
struct ContactState {
  std::vector<SingleContact> contacts;
  /// The typed state (allocates; not for the haptic tick).
  CompositeState Key() const;
  /// Canonical string (`architecture.md` §4.3); allocates, for the edges.
  std::string ToString() const;
  /// True if every contact is stable (N is stable).
  bool stable() const;
  /// True if both hold the same contacts (class, object, DLO feature, obstacle feature).
  bool SameKeys(const ContactState& other) const;
};

/// Writes the canonical string of `state` into out[0, capacity) without allocating, always
/// NUL-terminated; a string that does not fit is cut and ends in '~'. Returns its length.
/// @pre capacity >= 2.
size_t FormatState(const ContactState& state, char* out, size_t capacity);

/// Merges raw contacts per object (`contact-states.md` §6.4) in place: on one object, a contact
/// whose obstacle feature bounds another's (edge of a face, vertex of an edge) on the same or
/// an adjacent segment is absorbed, a DLO-end contact is absorbed by a body contact on the
/// adjacent segment, duplicates are removed; the result is sorted canonically. Allocation-free
/// when `scratch` has capacity for contacts->size() entries.
struct ComposeScratch {
  std::vector<unsigned char> drop;
  std::vector<int> order;  ///< Contacts by (object, segment): the neighbours of one are a range.
  void Reserve(size_t n) {
    drop.reserve(n);
    order.reserve(n);
  }
};
void ComposeInPlace(const world::Scene& scene, std::vector<SingleContact>* contacts, ComposeScratch* scratch);

/// As ComposeInPlace, returning a new state (allocates).
ContactState Compose(const world::Scene& scene, std::vector<SingleContact> contacts);

}  // namespace virep::contact
