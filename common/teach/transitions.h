// State transitions: extraction from runs, validation against the transition graph with
// feature incidence, and composition into 2- and 3-state transitions (`contact-states.md` §3,
// §6.8).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/contact/state.h"
#include "common/teach/runs.h"
#include "common/world/scene.h"

namespace virep::teach {

/// A single-contact class, or nullopt for "no contact" (N) in the transition graph.
using MaybeClass = std::optional<contact::ContactClass>;

/// One single-contact change.
struct ContactChange {
  int object_id{0};
  std::optional<contact::ContactKey> before;  ///< nullopt: the contact appears.
  std::optional<contact::ContactKey> after;   ///< nullopt: the contact disappears.
  MaybeClass before_class() const { return before ? MaybeClass(before->cls) : std::nullopt; }
  MaybeClass after_class() const { return after ? MaybeClass(after->cls) : std::nullopt; }
};

/// One transition between consecutive (stable) states, possibly through an unstable one. A
/// step is one contact event: one single-contact change, or several changes on the parts of
/// one composed object at the same moment.
struct Transition {
  contact::CompositeState from;
  std::optional<contact::CompositeState> via;  ///< Unstable intermediate (3-state transition).
  contact::CompositeState to;
  long first{0};     ///< First sample of the run after `from` (the via run, or the to run).
  long to_first{0};  ///< First sample of the `to` run.
  int from_run{0};   ///< Index of the `from` run in the run list.
  /// The changes of the first step (from -> via, or from -> to), then those of the second.
  std::vector<ContactChange> changes;
  size_t first_step_changes{0};  ///< How many of `changes` belong to the first step.
  bool valid{true};
  std::string note;   ///< "inserted missed V/E", "split simultaneous changes", "impossible: ...".
  std::string skill;  ///< Filled by the skill mapping.
};

/// True if single-contact classes a and b (nullopt = N) are adjacent in the transition graph.
bool ClassesAdjacent(MaybeClass a, MaybeClass b);

/// The unstable class through which a -> b passes if they are not adjacent, if any.
MaybeClass MissedIntermediate(MaybeClass a, MaybeClass b);

/// True if the obstacle features of a change are incident (V/F(f) -> V/E(e) needs e on the
/// boundary of f, E/E(e) -> E/V(v) needs v on e, a change that keeps the kind keeps the
/// feature). Unknown features (-1) are not checked.
bool FeaturesIncident(const geometry::ConvexPolyhedron& poly, const contact::ContactKey& a,
                      const contact::ContactKey& b);

/// Turns runs into validated transitions. Each pair of consecutive runs must differ by one
/// contact event along an edge of the graph with incident features; a change between
/// non-adjacent classes gets the missed unstable intermediate inserted (with its feature),
/// several simultaneous changes on different objects are split (one transition each,
/// disappearances first) while changes on the parts of one group stay one event, anything
/// else is flagged invalid. An unstable run between two runs becomes the via state of one
/// 3-state transition. Objects are looked up in `scene` by id.
std::vector<Transition> ExtractTransitions(const std::vector<Run>& runs, const world::Scene& scene);

}  // namespace virep::teach
