#include "common/teach/runs.h"

#include <limits>

#include "common/base/check.h"

namespace virep::teach {

std::vector<Run> BuildRuns(const std::vector<std::string>& states, const std::vector<bool>& stable) {
  VIREP_THROW_UNLESS(states.size() == stable.size());
  std::vector<Run> runs;
  for (size_t i = 0; i < states.size(); ++i) {
    if (!runs.empty() && runs.back().state == states[i]) {
      runs.back().last = static_cast<long>(i);
    } else {
      runs.push_back(Run{static_cast<long>(i), static_cast<long>(i), states[i], stable[i]});
    }
  }
  return runs;
}

std::vector<Run> RemoveFlicker(std::vector<Run> runs, const std::vector<double>& t, double window) {
  auto duration = [&](const Run& r) {
    const size_t end = static_cast<size_t>(r.last + 1) < t.size() ? r.last + 1 : r.last;
    return t.at(end) - t.at(r.first);
  };
  for (;;) {
    size_t best = 0;
    double best_duration = std::numeric_limits<double>::infinity();
    for (size_t i = 1; i + 1 < runs.size(); ++i) {
      if (runs[i - 1].state != runs[i + 1].state) continue;
      const double d = duration(runs[i]);
      if (d < window && d < best_duration) {
        best_duration = d;
        best = i;
      }
    }
    if (best == 0) break;
    runs[best - 1].last = runs[best + 1].last;
    runs.erase(runs.begin() + best, runs.begin() + best + 2);
  }
  return runs;
}

}  // namespace virep::teach
