#include "common/teach/runs.h"

#include <limits>

#include "common/base/check.h"

namespace virep::teach {

std::vector<Run> BuildRuns(const std::vector<contact::CompositeState>& states) {
  std::vector<Run> runs;
  for (size_t i = 0; i < states.size(); ++i) {
    if (!runs.empty() && runs.back().state == states[i]) {
      runs.back().last = static_cast<long>(i);
    } else {
      runs.push_back(Run{static_cast<long>(i), static_cast<long>(i), states[i], states[i].stable()});
    }
  }
  return runs;
}

std::vector<Run> RemoveFlicker(std::vector<Run> runs, const std::vector<double>& t, double window) {
  auto duration = [&](const Run& r) {
    const size_t end = static_cast<size_t>(r.last + 1) < t.size() ? r.last + 1 : r.last;
    return t.at(end) - t.at(r.first);
  };

  // 1. Chatter between two lasting runs P and Q: a stretch of short runs whose states are all
  //    P's or Q's is tremor around one change. Adjacent runs differ, so the stretch alternates
  //    Q, P, Q, ... and Q starts at its first sample (the first touch, or the first loss). A
  //    short run in a third state is a real state and keeps the stretch as is.
  std::vector<Run> out;
  size_t i = 0;
  while (i < runs.size()) {
    out.push_back(runs[i]);
    const bool lasting = i == 0 || duration(runs[i]) >= window;  // The first run counts as lasting.
    size_t q = i + 1;
    while (lasting && q < runs.size() && duration(runs[q]) < window) ++q;
    bool chatter = lasting && q < runs.size();  // (With no short run between, a no-op.)
    for (size_t k = i + 1; chatter && k < q; ++k) {
      chatter = runs[k].state == runs[i].state || runs[k].state == runs[q].state;
    }
    if (!chatter) {
      ++i;
      continue;
    }
    runs[q].first = runs[i + 1].first;
    i = q;
  }
  runs.swap(out);

  // 2. Remaining A, B, A with a short B: delete the shortest B first and merge.
  for (;;) {
    size_t best = 0;
    double best_duration = std::numeric_limits<double>::infinity();
    for (size_t k = 1; k + 1 < runs.size(); ++k) {
      if (runs[k - 1].state != runs[k + 1].state) continue;
      const double d = duration(runs[k]);
      if (d < window && d < best_duration) {
        best_duration = d;
        best = k;
      }
    }
    if (best == 0) break;
    runs[best - 1].last = runs[best + 1].last;
    runs.erase(runs.begin() + best, runs.begin() + best + 2);
  }
  return runs;
}

}  // namespace virep::teach
