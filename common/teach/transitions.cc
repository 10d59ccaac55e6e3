#include "common/teach/transitions.h"

#include <algorithm>
#include <utility>

namespace virep::teach {

namespace {

using contact::CompositeState;
using contact::ContactClass;
using contact::ContactKey;
using contact::FeatureKind;
using contact::kUnknownFeature;

constexpr MaybeClass kN = std::nullopt;

// contact-states.md §3.1: solid (stable-stable) and dotted (through unstable) edges, plus the
// sub-variant change E/E-2 <-> E/E-1. Each edge is listed once; adjacency is symmetric.
constexpr std::pair<MaybeClass, MaybeClass> kGraph[] = {
    {kN, ContactClass::kVF},
    {kN, ContactClass::kEF},
    {kN, ContactClass::kEE2},
    {ContactClass::kVF, ContactClass::kEF},
    {ContactClass::kEF, ContactClass::kEE2},
    {ContactClass::kVF, ContactClass::kVE},
    {ContactClass::kVE, kN},
    {ContactClass::kVE, ContactClass::kEE2},
    {ContactClass::kVE, ContactClass::kEE1},
    {ContactClass::kVE, ContactClass::kVV},
    {ContactClass::kVV, ContactClass::kEV},
    {ContactClass::kEE2, ContactClass::kEV},
    {ContactClass::kEV, kN},
    {ContactClass::kEF, ContactClass::kEE1},
    {ContactClass::kEE1, kN},
    {ContactClass::kEE1, ContactClass::kEV},
    {kN, ContactClass::kVV},
    {ContactClass::kEE2, ContactClass::kEE1},
};

bool IsUnstable(MaybeClass c) { return c && !contact::IsStable(*c); }

std::string ClassText(MaybeClass c) { return c ? contact::ClassName(*c) : "N"; }

const geometry::ConvexPolyhedron* ShapeOf(const world::Scene& scene, int object_id) {
  const int index = scene.IndexOfId(object_id);
  return index < 0 ? nullptr : &scene.objects()[index].shape;
}

// Parts of one composed object form one group; an object without a group is its own.
std::string GroupOf(const world::Scene& scene, int object_id) {
  const int index = scene.IndexOfId(object_id);
  if (index >= 0 && !scene.objects()[index].group.empty()) return "g:" + scene.objects()[index].group;
  return "#" + std::to_string(object_id);
}

CompositeState Apply(const CompositeState& state, const std::vector<ContactChange>& changes) {
  std::vector<ContactKey> items = state.items();
  for (const ContactChange& c : changes) {
    if (c.before) {
      const auto it = std::find(items.begin(), items.end(), *c.before);
      if (it != items.end()) items.erase(it);
    }
    if (c.after) items.push_back(*c.after);
  }
  return CompositeState(std::move(items));
}

// Why a single change is not a valid step, or "" when it is.
std::string CheckChange(const world::Scene& scene, const ContactChange& c) {
  if (!ClassesAdjacent(c.before_class(), c.after_class())) {
    return "impossible: " + ClassText(c.before_class()) + " -> " + ClassText(c.after_class()) +
           " on object " + std::to_string(c.object_id) + " is not an edge of the transition graph";
  }
  const geometry::ConvexPolyhedron* poly = ShapeOf(scene, c.object_id);
  if (c.before && c.after && poly && !FeaturesIncident(*poly, *c.before, *c.after)) {
    return "impossible: " + ClassText(c.before_class()) + " -> " + ClassText(c.after_class()) +
           " on object " + std::to_string(c.object_id) + " between features " +
           std::to_string(c.before->feature) + " and " + std::to_string(c.after->feature) +
           " that are not incident";
  }
  return "";
}

// Pairs removed and added contacts on the same object as one change of class or feature.
std::vector<ContactChange> PairChanges(std::vector<ContactKey> removed, std::vector<ContactKey> added) {
  std::vector<ContactChange> changes;
  for (const ContactKey& r : removed) {
    const auto match = std::find_if(added.begin(), added.end(),
                                    [&](const ContactKey& a) { return a.object_id == r.object_id; });
    if (match != added.end()) {
      changes.push_back({r.object_id, r, *match});
      added.erase(match);
    } else {
      changes.push_back({r.object_id, r, std::nullopt});
    }
  }
  for (const ContactKey& a : added) changes.push_back({a.object_id, std::nullopt, a});
  return changes;
}

// Order of events split from one run boundary: disappearances, then changes, then
// appearances (V contacts first, then by object id).
int EventRank(const std::vector<ContactChange>& event) {
  int rank = 0;
  for (const ContactChange& c : event) rank = std::max(rank, !c.after ? 0 : (!c.before ? 2 : 1));
  return rank;
}

struct Step {
  CompositeState from, to;
  std::vector<ContactChange> changes;
  std::string note;
  bool valid{true};
  bool inserted{false};  // First half of an inserted missed intermediate.
};

// Splits one run boundary into contact events (one per group), each a step.
std::vector<Step> Diff(const CompositeState& from, const CompositeState& to, const world::Scene& scene) {
  std::vector<ContactKey> removed, added;
  std::set_difference(from.items().begin(), from.items().end(), to.items().begin(), to.items().end(),
                      std::back_inserter(removed), contact::CanonicalLess);
  std::set_difference(to.items().begin(), to.items().end(), from.items().begin(), from.items().end(),
                      std::back_inserter(added), contact::CanonicalLess);
  std::vector<std::pair<std::string, std::vector<ContactChange>>> events;
  for (ContactChange& c : PairChanges(std::move(removed), std::move(added))) {
    const std::string group = GroupOf(scene, c.object_id);
    auto it = std::find_if(events.begin(), events.end(), [&](const auto& e) { return e.first == group; });
    if (it == events.end()) it = events.insert(events.end(), {group, {}});
    it->second.push_back(std::move(c));
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const auto& a, const auto& b) { return EventRank(a.second) < EventRank(b.second); });
  std::vector<Step> steps;
  CompositeState current = from;
  for (auto& [group, changes] : events) {
    Step s;
    s.from = current;
    s.to = Apply(current, changes);
    for (const ContactChange& c : changes) {
      const std::string why = CheckChange(scene, c);
      if (!why.empty() && s.valid) {
        s.valid = false;
        s.note = why;
      }
    }
    if (events.size() > 1) s.note += std::string(s.note.empty() ? "" : "; ") + "split from simultaneous changes";
    s.changes = std::move(changes);
    current = s.to;
    steps.push_back(std::move(s));
  }
  return steps;
}

int SharedEdge(const geometry::ConvexPolyhedron& poly, int fa, int fb) {
  for (int e = 0; e < static_cast<int>(poly.edges().size()); ++e) {
    const auto& f = poly.edges()[e].f;
    if ((f[0] == fa && f[1] == fb) || (f[0] == fb && f[1] == fa)) return e;
  }
  return kUnknownFeature;
}

int SharedVertex(const geometry::ConvexPolyhedron& poly, int ea, int eb) {
  for (int va : poly.edges()[ea].v) {
    for (int vb : poly.edges()[eb].v) {
      if (va == vb) return va;
    }
  }
  return kUnknownFeature;
}

// The missed intermediate contact between `before` and `after` in class `mid`: its obstacle
// feature is the one of before or after of that kind, or the feature they share.
ContactKey MidKey(const geometry::ConvexPolyhedron* poly, const ContactChange& c, ContactClass mid) {
  ContactKey k{mid, c.object_id, contact::DloFeature::kE, kUnknownFeature};
  if (contact::IsVertexClass(mid)) {
    k.dlo = c.before && c.before->dlo != contact::DloFeature::kE ? c.before->dlo
            : c.after && c.after->dlo != contact::DloFeature::kE ? c.after->dlo
                                                                 : contact::DloFeature::kV0;
  }
  const FeatureKind kind = contact::KindOf(mid);
  if (c.after && c.after->kind() == kind) {
    k.feature = c.after->feature;
  } else if (c.before && c.before->kind() == kind) {
    k.feature = c.before->feature;
  } else if (poly && c.before && c.after && c.before->feature >= 0 && c.after->feature >= 0) {
    const FeatureKind kb = c.before->kind(), ka = c.after->kind();
    if (kind == FeatureKind::kEdge && kb == FeatureKind::kFace && ka == FeatureKind::kFace) {
      k.feature = SharedEdge(*poly, c.before->feature, c.after->feature);
    } else if (kind == FeatureKind::kVertex && kb == FeatureKind::kEdge && ka == FeatureKind::kEdge) {
      k.feature = SharedVertex(*poly, c.before->feature, c.after->feature);
    }
  }
  return k;
}

// A single invalid change with a missed unstable intermediate becomes two valid steps.
bool InsertMissed(const world::Scene& scene, const Step& s, std::vector<Step>* out) {
  if (s.valid || s.changes.size() != 1) return false;
  const ContactChange& c = s.changes[0];
  const MaybeClass mid = MissedIntermediate(c.before_class(), c.after_class());
  if (!mid) return false;
  const ContactKey k = MidKey(ShapeOf(scene, c.object_id), c, *mid);
  const ContactChange first{c.object_id, c.before, k}, second{c.object_id, k, c.after};
  if (!CheckChange(scene, first).empty() || !CheckChange(scene, second).empty()) return false;
  if (c.before && c.after && c.before->feature >= 0 && k.feature < 0) return false;
  const std::string note = "inserted missed " + std::string(contact::ClassName(*mid));
  Step a{s.from, Apply(s.from, {first}), {first}, note, true, true};
  Step b{a.to, s.to, {second}, note, true, false};
  out->push_back(std::move(a));
  out->push_back(std::move(b));
  return true;
}

bool IntoUnstable(const Step& s) {
  if (s.inserted) return true;
  return std::any_of(s.changes.begin(), s.changes.end(),
                     [](const ContactChange& c) { return IsUnstable(c.after_class()); });
}

}  // namespace

bool ClassesAdjacent(MaybeClass a, MaybeClass b) {
  return std::any_of(std::begin(kGraph), std::end(kGraph), [&](const auto& e) {
    return (e.first == a && e.second == b) || (e.first == b && e.second == a);
  });
}

MaybeClass MissedIntermediate(MaybeClass a, MaybeClass b) {
  // Prefer an intermediate that keeps the DLO feature: a tip stays a tip (V/F -> V/E -> V/F'),
  // a body stays a body (E/E-2 -> E/V -> E/E-2').
  const bool tip = (a && contact::IsVertexClass(*a)) || (b && contact::IsVertexClass(*b));
  using C = ContactClass;
  const std::initializer_list<C> tip_first = {C::kVE, C::kVV, C::kEE1, C::kEV};
  const std::initializer_list<C> body_first = {C::kEV, C::kEE1, C::kVE, C::kVV};
  for (ContactClass mid : tip ? tip_first : body_first) {
    if (ClassesAdjacent(a, mid) && ClassesAdjacent(mid, b)) return mid;
  }
  return std::nullopt;
}

bool FeaturesIncident(const geometry::ConvexPolyhedron& poly, const ContactKey& a, const ContactKey& b) {
  if (a.feature < 0 || b.feature < 0) return true;
  FeatureKind ka = a.kind(), kb = b.kind();
  int fa = a.feature, fb = b.feature;
  if (ka == kb) return fa == fb;
  if (static_cast<int>(ka) > static_cast<int>(kb)) {  // Order: face < edge < vertex.
    std::swap(ka, kb);
    std::swap(fa, fb);
  }
  const auto within = [](int x, int n) { return x >= 0 && x < n; };
  if (ka == FeatureKind::kFace && kb == FeatureKind::kEdge) {
    if (!within(fb, static_cast<int>(poly.edges().size()))) return false;
    return poly.edges()[fb].f[0] == fa || poly.edges()[fb].f[1] == fa;
  }
  if (ka == FeatureKind::kEdge && kb == FeatureKind::kVertex) {
    if (!within(fa, static_cast<int>(poly.edges().size()))) return false;
    return poly.edges()[fa].v[0] == fb || poly.edges()[fa].v[1] == fb;
  }
  if (!within(fa, static_cast<int>(poly.faces().size()))) return false;
  const auto& vs = poly.faces()[fa].vertices;
  return std::find(vs.begin(), vs.end(), fb) != vs.end();
}

std::vector<Transition> ExtractTransitions(const std::vector<Run>& runs, const world::Scene& scene) {
  struct Boundary {
    Step step;
    long first;
    int from_run;
  };
  std::vector<Boundary> steps;
  for (size_t i = 0; i + 1 < runs.size(); ++i) {
    for (Step& s : Diff(runs[i].state, runs[i + 1].state, scene)) {
      std::vector<Step> inserted;
      if (!InsertMissed(scene, s, &inserted)) inserted.push_back(std::move(s));
      for (Step& x : inserted) steps.push_back({std::move(x), runs[i + 1].first, static_cast<int>(i)});
    }
  }

  // Compose: a step into an unstable contact followed by another step is one 3-state transition.
  std::vector<Transition> out;
  for (size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k].step;
    Transition t;
    t.from = s.from;
    t.first = steps[k].first;
    t.from_run = steps[k].from_run;
    t.changes = s.changes;
    t.first_step_changes = s.changes.size();
    t.valid = s.valid;
    t.note = s.note;
    if (IntoUnstable(s) && k + 1 < steps.size()) {
      const Step& next = steps[k + 1].step;
      t.via = s.to;
      t.to = next.to;
      t.to_first = steps[k + 1].first;
      t.changes.insert(t.changes.end(), next.changes.begin(), next.changes.end());
      t.valid = t.valid && next.valid;
      if (!next.note.empty() && next.note != t.note) t.note += (t.note.empty() ? "" : "; ") + next.note;
      ++k;
    } else {
      t.to = s.to;
      t.to_first = steps[k].first;
    }
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace virep::teach
