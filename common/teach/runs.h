// Runs of equal contact states and the removal of tremor flicker (`contact-states.md` §6.8).
#pragma once

#include <vector>

#include "common/contact/state.h"

namespace virep::teach {

/// A maximal stretch of samples with one selected state (typed: a change of obstacle feature
/// on the same object starts a new run).
struct Run {
  long first{0};
  long last{0};
  contact::CompositeState state;
  bool stable{true};
  long undone{0};    ///< Frames of the run the solver undid (its DLO shape is stale there).
  long rejected{0};  ///< Device poses of the run that were not used (held).
  long length() const { return last - first + 1; }
};

/// Run-length encodes per-sample states.
std::vector<Run> BuildRuns(const std::vector<contact::CompositeState>& states);

/// Removes flicker in two passes. (1) A stretch of runs shorter than `window` seconds between
/// two lasting runs P and Q (the first run counts as lasting), whose states are all P's or
/// Q's, is tremor around one change: it becomes Q, which so starts where P ends (the first
/// touch or first loss). (2) Then, repeatedly, the shortest remaining run B lasting less than
/// `window` between equal neighbours (A, B, A -> A; of equally short ones the earliest) is
/// merged away. A short run in a third state between different states is a real state and
/// survives (Table 1's E/F,4 lasts two samples); the first and last runs are never removed.
/// `t` holds the sample times (s); a run lasts t[last + 1] - t[first] (the last run to t[last]).
/// @pre `runs` as BuildRuns gives them: contiguous, adjacent states different.
std::vector<Run> RemoveFlicker(std::vector<Run> runs, const std::vector<double>& t, double window);

}  // namespace virep::teach
