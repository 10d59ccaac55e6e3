// State transitions: extraction from runs, validation against the transition graph, and
// composition into 2- and 3-state transitions (`contact-states.md` §3, §6.8).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/teach/runs.h"

namespace virep::teach {

/// The one single-contact change of a validated transition step.
struct ContactChange {
  int object_id{0};
  std::string before;  ///< Class before ("V/F"), or "" when the contact appears.
  std::string after;   ///< Class after, or "" when the contact disappears.
};

/// One transition between consecutive (stable) states, possibly through an unstable one.
struct Transition {
  std::string from;
  std::optional<std::string> via;  ///< Unstable intermediate state (3-state transition).
  std::string to;
  long first{0};  ///< First sample of the run after `from` (the via run, or the to run).
  long to_first{0};  ///< First sample of the `to` run.
  int from_run{0};   ///< Index of the `from` run in the run list.
  std::vector<ContactChange> changes;  ///< from -> via -> to, one change per step.
  bool valid{true};
  std::string note;   ///< "inserted missed V/E", "split simultaneous changes", "impossible: ...".
  std::string skill;  ///< Filled by the skill mapping.
};

/// True if single-contact classes a and b (or "N") are adjacent in the transition graph.
bool ClassesAdjacent(const std::string& a, const std::string& b);

/// The unstable class through which a -> b passes if they are not adjacent, if any.
std::optional<std::string> MissedIntermediate(const std::string& a, const std::string& b);

/// Turns runs into validated transitions. Each pair of consecutive runs must differ by one
/// single-contact change along an edge of the graph; a change between non-adjacent classes
/// gets the missed unstable intermediate inserted, several simultaneous changes are split (one
/// transition each, disappearances first), anything else is flagged invalid. An unstable run
/// between two runs becomes the via state of one 3-state transition.
std::vector<Transition> ExtractTransitions(const std::vector<Run>& runs);

}  // namespace virep::teach
