// Runs of equal contact states and the removal of tremor flicker (`contact-states.md` §6.8).
#pragma once

#include <string>
#include <vector>

namespace virep::teach {

/// A maximal stretch of samples with one selected state.
struct Run {
  long first{0};
  long last{0};
  std::string state;
  bool stable{true};
  long length() const { return last - first + 1; }
};

/// Run-length encodes per-sample states. `stable[i]` tells whether states[i] is stable.
std::vector<Run> BuildRuns(const std::vector<std::string>& states, const std::vector<bool>& stable);

/// Removes flicker: repeatedly deletes the shortest run B lasting less than `window` seconds
/// whose neighbours are equal (A, B, A -> A), merging the three. Never deletes the first or last
/// run, and never a short run between different states (a real short state survives).
/// `t` holds the sample times (s); a run lasts t[last + 1] - t[first] (the last run to t[last]).
std::vector<Run> RemoveFlicker(std::vector<Run> runs, const std::vector<double>& t, double window);

}  // namespace virep::teach
