#include "common/teach/transitions.h"

#include <algorithm>
#include <map>
#include <set>
#include <utility>

#include "common/contact/composite.h"

namespace virep::teach {

namespace {

using Edge = std::pair<std::string, std::string>;

const std::set<Edge>& Graph() {
  // contact-states.md §3.1: solid (stable-stable) and dotted (through unstable) edges, plus
  // the sub-variant change E/E-2 <-> E/E-1.
  static const std::set<Edge> kGraph = [] {
    const std::vector<Edge> edges = {
        {"N", "V/F"},     {"N", "E/F"},     {"N", "E/E-2"},   {"V/F", "E/F"},
        {"E/F", "E/E-2"}, {"V/F", "V/E"},   {"V/E", "N"},     {"V/E", "E/E-2"},
        {"V/E", "E/E-1"}, {"V/E", "V/V"},   {"V/V", "E/V"},   {"E/E-2", "E/V"},
        {"E/V", "N"},     {"E/F", "E/E-1"}, {"E/E-1", "N"},   {"E/E-1", "E/V"},
        {"N", "V/V"},     {"E/E-2", "E/E-1"}};
    std::set<Edge> g;
    for (const auto& [a, b] : edges) {
      g.insert({a, b});
      g.insert({b, a});
    }
    return g;
  }();
  return kGraph;
}

bool IsUnstableClass(const std::string& c) {
  return c == "V/E" || c == "V/V" || c == "E/V" || c == "E/E-1";
}

std::multiset<std::pair<std::string, int>> Parse(const std::string& state) {
  std::vector<std::pair<std::string, int>> items;
  contact::ParseStateString(state, &items);
  return {items.begin(), items.end()};
}

std::string Render(const std::multiset<std::pair<std::string, int>>& items) {
  if (items.empty()) return "N";
  std::vector<std::pair<std::string, int>> v(items.begin(), items.end());
  // Canonical order: V contacts first, then object id (the class order within one object is
  // not recoverable from strings; use the class name).
  std::sort(v.begin(), v.end(), [](const auto& x, const auto& y) {
    const bool xv = x.first[0] == 'V', yv = y.first[0] == 'V';
    if (xv != yv) return xv;
    if (x.second != y.second) return x.second < y.second;
    return x.first < y.first;
  });
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) out += " & ";
    out += v[i].first + "," + std::to_string(v[i].second);
  }
  return out;
}

struct Step {
  std::string from, to;
  ContactChange change;
  bool valid{true};
  std::string note;
};

// Splits run-to-run differences into single-contact steps.
std::vector<Step> Diff(const std::string& from, const std::string& to) {
  auto a = Parse(from), b = Parse(to);
  std::multiset<std::pair<std::string, int>> common;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::inserter(common, common.end()));
  std::vector<std::pair<std::string, int>> removed, added;
  std::set_difference(a.begin(), a.end(), common.begin(), common.end(), std::back_inserter(removed));
  std::set_difference(b.begin(), b.end(), common.begin(), common.end(), std::back_inserter(added));

  // Pair a removed and an added contact on the same object as one change of class.
  std::vector<ContactChange> changes;
  for (auto it = removed.begin(); it != removed.end();) {
    auto match = std::find_if(added.begin(), added.end(),
                              [&](const auto& x) { return x.second == it->second; });
    if (match != added.end()) {
      changes.push_back({it->second, it->first, match->first});
      added.erase(match);
      it = removed.erase(it);
    } else {
      ++it;
    }
  }
  // Additions in canonical order: V contacts first, then by object id.
  std::sort(added.begin(), added.end(), [](const auto& x, const auto& y) {
    const bool xv = x.first[0] == 'V', yv = y.first[0] == 'V';
    if (xv != yv) return xv;
    return x.second < y.second;
  });
  std::vector<ContactChange> ordered;
  for (const auto& r : removed) ordered.push_back({r.second, r.first, ""});
  for (const auto& c : changes) ordered.push_back(c);
  for (const auto& x : added) ordered.push_back({x.second, "", x.first});

  std::vector<Step> steps;
  auto current = a;
  const bool split = ordered.size() > 1;
  for (const ContactChange& c : ordered) {
    Step s;
    s.from = Render(current);
    s.change = c;
    if (!c.before.empty()) current.erase(current.find({c.before, c.object_id}));
    if (!c.after.empty()) current.insert({c.after, c.object_id});
    s.to = Render(current);
    const std::string before = c.before.empty() ? "N" : c.before;
    const std::string after = c.after.empty() ? "N" : c.after;
    if (!ClassesAdjacent(before, after)) {
      s.valid = false;
      s.note = "impossible: " + before + " -> " + after + " on object " +
               std::to_string(c.object_id) + " is not an edge of the transition graph";
    }
    if (split) s.note += std::string(s.note.empty() ? "" : "; ") + "split from simultaneous changes";
    steps.push_back(std::move(s));
  }
  if (!steps.empty()) steps.back().to = to;  // Keep the observed string for the final state.
  return steps;
}

}  // namespace

bool ClassesAdjacent(const std::string& a, const std::string& b) {
  return Graph().count({a, b}) > 0;
}

std::optional<std::string> MissedIntermediate(const std::string& a, const std::string& b) {
  for (const char* mid : {"V/E", "E/E-1", "E/V", "V/V"}) {
    if (ClassesAdjacent(a, mid) && ClassesAdjacent(mid, b)) return std::string(mid);
  }
  return std::nullopt;
}

std::vector<Transition> ExtractTransitions(const std::vector<Run>& runs) {
  // Expand every run boundary into single-change steps, marking where each step starts.
  struct Boundary {
    Step step;
    long first;
    int from_run;
    bool unstable_to;
  };
  std::vector<Boundary> steps;
  for (size_t i = 0; i + 1 < runs.size(); ++i) {
    std::vector<Step> s = Diff(runs[i].state, runs[i + 1].state);
    for (size_t k = 0; k < s.size(); ++k) {
      // A class change between non-adjacent classes: insert the missed unstable intermediate.
      const std::string before = s[k].change.before.empty() ? "N" : s[k].change.before;
      const std::string after = s[k].change.after.empty() ? "N" : s[k].change.after;
      if (!s[k].valid) {
        if (auto mid = MissedIntermediate(before, after)) {
          Step first = s[k], second = s[k];
          first.change.after = *mid;
          auto items = Parse(s[k].from);
          if (!s[k].change.before.empty()) items.erase(items.find({s[k].change.before, s[k].change.object_id}));
          items.insert({*mid, s[k].change.object_id});
          first.to = Render(items);
          first.valid = true;
          first.note = "inserted missed " + *mid;
          second.from = first.to;
          second.change.before = *mid;
          second.valid = true;
          second.note = first.note;
          steps.push_back({first, runs[i + 1].first, static_cast<int>(i), true});
          steps.push_back({second, runs[i + 1].first, static_cast<int>(i), false});
          continue;
        }
      }
      steps.push_back({s[k], runs[i + 1].first, static_cast<int>(i), false});
    }
  }

  // Compose: a step into an unstable state followed by another step is one 3-state transition.
  std::vector<Transition> out;
  for (size_t k = 0; k < steps.size(); ++k) {
    Transition t;
    t.from = steps[k].step.from;
    t.first = steps[k].first;
    t.from_run = steps[k].from_run;
    t.changes.push_back(steps[k].step.change);
    t.valid = steps[k].step.valid;
    t.note = steps[k].step.note;
    const std::string after = steps[k].step.change.after;
    const bool into_unstable = steps[k].unstable_to || IsUnstableClass(after);
    if (into_unstable && k + 1 < steps.size()) {
      t.via = steps[k].step.to;
      t.to = steps[k + 1].step.to;
      t.to_first = steps[k + 1].first;
      t.changes.push_back(steps[k + 1].step.change);
      t.valid = t.valid && steps[k + 1].step.valid;
      if (!steps[k + 1].step.note.empty() && steps[k + 1].step.note != t.note) {
        t.note += (t.note.empty() ? "" : "; ") + steps[k + 1].step.note;
      }
      ++k;
    } else {
      t.to = steps[k].step.to;
      t.to_first = steps[k].first;
    }
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace virep::teach
