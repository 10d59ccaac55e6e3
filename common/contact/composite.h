// Composite contact states: per-object merging and the canonical state string.
#pragma once

#include <string>
#include <vector>

#include "common/contact/contact.h"
#include "common/world/scene.h"

namespace virep::contact {

/// The set of single contacts at one instant, merged and in canonical order.
struct ContactState {
  std::vector<SingleContact> contacts;
  /// Canonical string (`architecture.md` §4.3): "N", or labels joined by " & ", V contacts
  /// first, then by object id, then F < E < V, then feature id.
  std::string ToString() const;
  /// True if every contact is stable (N is stable).
  bool stable() const;
};

/// Merges raw contacts per object (`contact-states.md` §6.4): on one object, a contact whose
/// obstacle feature bounds another's (edge of a face, vertex of an edge) on the same or an
/// adjacent segment is absorbed, a DLO-end contact is absorbed by a body contact on the
/// adjacent segment, duplicates are removed; the result is sorted canonically.
ContactState Compose(const world::Scene& scene, std::vector<SingleContact> contacts);

/// Parses a canonical state string into (class name, object id) pairs; for validation of
/// stored or user-given states. Returns false on a malformed string.
bool ParseStateString(const std::string& state, std::vector<std::pair<std::string, int>>* out);

}  // namespace virep::contact
