#include "common/contact/composite.h"

#include <algorithm>
#include <utility>
#include <charconv>
#include <cstring>

#include "common/base/check.h"
#include <tuple>

namespace virep::contact {

namespace {

bool IsVertexDlo(const SingleContact& c) { return c.dlo != DloFeature::kE; }

bool Contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// True if A's obstacle feature bounds B's: faces(B) is a proper subset of faces(A), where a
// face is {f}, an edge {f_a, f_b} and a vertex its incident faces. On a convex polyhedron a
// face bounds nothing, two distinct vertices never nest, and a vertex has at least 3 faces.
bool Bounds(const geometry::ConvexPolyhedron& poly, const SingleContact& A, const SingleContact& B) {
  if (A.kind == FeatureKind::kFace || A.kind == B.kind) return false;
  if (A.kind == FeatureKind::kEdge) {
    const auto& e = poly.edges()[A.feature];
    return B.kind == FeatureKind::kFace && (e.f[0] == B.feature || e.f[1] == B.feature);
  }
  const std::vector<int>& vf = poly.vertex_faces(A.feature);
  if (B.kind == FeatureKind::kFace) return Contains(vf, B.feature);
  const auto& e = poly.edges()[B.feature];
  return Contains(vf, e.f[0]) && Contains(vf, e.f[1]);
}

}  // namespace

CompositeState ContactState::Key() const {
  std::vector<ContactKey> keys;
  keys.reserve(contacts.size());
  for (const SingleContact& c : contacts) keys.push_back(ContactKey::Of(c));
  return CompositeState(std::move(keys));
}

std::string ContactState::ToString() const { return Key().ToString(); }

bool ContactState::stable() const {
  return std::all_of(contacts.begin(), contacts.end(),
                     [](const SingleContact& c) { return IsStable(c.cls); });
}

bool ContactState::SameKeys(const ContactState& other) const {
  return std::equal(contacts.begin(), contacts.end(), other.contacts.begin(), other.contacts.end(),
                    [](const SingleContact& a, const SingleContact& b) {
                      return ContactKey::Of(a) == ContactKey::Of(b);
                    });
}

size_t FormatState(const ContactState& state, char* out, size_t capacity) {
  VIREP_THROW_UNLESS(capacity >= 2);
  size_t n = 0;
  bool cut = false;
  const auto put = [&](const char* text, size_t len) {
    if (cut) return;
    if (n + len >= capacity) {
      cut = true;
      return;
    }
    std::memcpy(out + n, text, len);
    n += len;
  };
  if (state.contacts.empty()) put("N", 1);
  for (size_t i = 0; i < state.contacts.size(); ++i) {
    if (i) put(" & ", 3);
    const char* cls = ClassName(state.contacts[i].cls);
    put(cls, std::strlen(cls));
    char id[16];
    const auto [end, ec] = std::to_chars(id, id + sizeof(id), state.contacts[i].object_id);
    put(",", 1);
    put(id, ec == std::errc() ? static_cast<size_t>(end - id) : 0);
  }
  if (cut) {
    n = std::min(n, capacity - 2);
    out[n++] = '~';
  }
  out[n] = '\0';
  return n;
}

void ComposeInPlace(const world::Scene& scene, std::vector<SingleContact>* contacts, ComposeScratch* scratch) {
  std::vector<SingleContact>& cs = *contacts;
  std::vector<unsigned char>& drop = scratch->drop;
  std::vector<int>& order = scratch->order;
  drop.assign(cs.size(), 0);
  order.resize(cs.size());
  for (size_t i = 0; i < cs.size(); ++i) order[i] = static_cast<int>(i);
  const auto place = [&](int i) { return std::pair<int, int>(cs[i].object_index, cs[i].segment); };
  // The keys are unique (the index breaks ties), so an order found sorted is the sorted one:
  // contacts come in segment order for each object, usually sorted already.
  const auto by_place = [&](int x, int y) { return std::pair(place(x), x) < std::pair(place(y), y); };
  if (!std::is_sorted(order.begin(), order.end(), by_place)) std::sort(order.begin(), order.end(), by_place);
  // In index order, each contact against the not yet absorbed ones on its object and the same
  // or an adjacent segment (whether a absorbs is an "any" over them: their order is free).
  for (size_t a = 0; a < cs.size(); ++a) {
    const SingleContact& A = cs[a];
    const auto lo = std::lower_bound(order.begin(), order.end(), std::pair(A.object_index, A.segment - 1),
                                     [&](int x, const std::pair<int, int>& key) { return place(x) < key; });
    for (auto it = lo; it != order.end() && place(*it) <= std::pair(A.object_index, A.segment + 1); ++it) {
      const auto b = static_cast<size_t>(*it);
      if (a == b || drop[b]) continue;
      const SingleContact& B = cs[b];
      const bool end_absorbed = IsVertexDlo(A) && !IsVertexDlo(B) && A.segment != B.segment;
      if (end_absorbed || Bounds(scene.objects()[A.object_index].shape, A, B)) {
        drop[a] = 1;
        break;
      }
    }
  }
  size_t kept = 0;
  for (size_t i = 0; i < cs.size(); ++i) {
    if (!drop[i]) cs[kept++] = cs[i];
  }
  cs.resize(kept);
  const auto less = [](const SingleContact& x, const SingleContact& y) {
    return CanonicalLess(ContactKey::Of(x), ContactKey::Of(y));
  };
  std::sort(cs.begin(), cs.end(), less);
  // Deduplicate identical (DLO class, obstacle feature) pairs, e.g. two body segments on one
  // face of one object.
  auto same = [](const SingleContact& x, const SingleContact& y) {
    return x.cls == y.cls && x.object_id == y.object_id && x.kind == y.kind &&
           x.feature == y.feature;
  };
  cs.erase(std::unique(cs.begin(), cs.end(), same), cs.end());
}

ContactState Compose(const world::Scene& scene, std::vector<SingleContact> contacts) {
  ComposeScratch scratch;
  ComposeInPlace(scene, &contacts, &scratch);
  return ContactState{std::move(contacts)};
}

}  // namespace virep::contact
