#include "common/contact/composite.h"

#include <algorithm>
#include <set>
#include <sstream>
#include <tuple>

namespace virep::contact {

namespace {

std::set<int> FacesOf(const geometry::ConvexPolyhedron& poly, FeatureKind kind, int feature) {
  switch (kind) {
    case FeatureKind::kFace: return {feature};
    case FeatureKind::kEdge: return {poly.edges()[feature].f[0], poly.edges()[feature].f[1]};
    case FeatureKind::kVertex: {
      const auto& fs = poly.vertex_faces(feature);
      return std::set<int>(fs.begin(), fs.end());
    }
  }
  return {};
}

bool IsVertexDlo(const SingleContact& c) { return c.dlo != DloFeature::kE; }

auto SortKey(const SingleContact& c) {
  return std::make_tuple(IsVertexDlo(c) ? 0 : 1, c.object_id, static_cast<int>(c.kind), c.feature,
                         static_cast<int>(c.cls));
}

}  // namespace

std::string ContactState::ToString() const {
  if (contacts.empty()) return "N";
  std::string out;
  for (size_t i = 0; i < contacts.size(); ++i) {
    if (i) out += " & ";
    out += contacts[i].Label();
  }
  return out;
}

bool ContactState::stable() const {
  return std::all_of(contacts.begin(), contacts.end(),
                     [](const SingleContact& c) { return IsStable(c.cls); });
}

ContactState Compose(const world::Scene& scene, std::vector<SingleContact> contacts) {
  std::vector<bool> drop(contacts.size(), false);
  for (size_t a = 0; a < contacts.size(); ++a) {
    for (size_t b = 0; b < contacts.size(); ++b) {
      if (a == b || drop[b]) continue;
      const SingleContact& A = contacts[a];
      const SingleContact& B = contacts[b];
      if (A.object_index != B.object_index || std::abs(A.segment - B.segment) > 1) continue;
      const auto& poly = scene.objects()[A.object_index].shape;
      const std::set<int> fa = FacesOf(poly, A.kind, A.feature);
      const std::set<int> fb = FacesOf(poly, B.kind, B.feature);
      // A's feature bounds B's: faces(B) is a proper subset of faces(A).
      const bool bounds = fb.size() < fa.size() &&
                          std::includes(fa.begin(), fa.end(), fb.begin(), fb.end());
      const bool end_absorbed = IsVertexDlo(A) && !IsVertexDlo(B) && A.segment != B.segment;
      if (bounds || end_absorbed) drop[a] = true;
    }
  }
  ContactState state;
  for (size_t i = 0; i < contacts.size(); ++i) {
    if (!drop[i]) state.contacts.push_back(std::move(contacts[i]));
  }
  std::sort(state.contacts.begin(), state.contacts.end(),
            [](const SingleContact& x, const SingleContact& y) { return SortKey(x) < SortKey(y); });
  // Deduplicate identical (DLO class, obstacle feature) pairs, e.g. two body segments on one
  // face of one object.
  auto same = [](const SingleContact& x, const SingleContact& y) {
    return x.cls == y.cls && x.object_id == y.object_id && x.kind == y.kind &&
           x.feature == y.feature;
  };
  state.contacts.erase(std::unique(state.contacts.begin(), state.contacts.end(), same),
                       state.contacts.end());
  return state;
}

bool ParseStateString(const std::string& state, std::vector<std::pair<std::string, int>>* out) {
  out->clear();
  if (state == "N") return true;
  static const std::set<std::string> kClasses = {"V/F", "V/E", "V/V", "E/F", "E/E-1", "E/E-2", "E/V"};
  size_t pos = 0;
  while (pos <= state.size()) {
    size_t end = state.find(" & ", pos);
    const std::string item = state.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    const size_t comma = item.find(',');
    if (comma == std::string::npos) return false;
    const std::string cls = item.substr(0, comma);
    const std::string id = item.substr(comma + 1);
    if (!kClasses.count(cls) || id.empty() || id.size() > 9 ||
        !std::all_of(id.begin(), id.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
      return false;
    }
    out->push_back({cls, std::stoi(id)});
    if (end == std::string::npos) break;
    pos = end + 3;
  }
  return !out->empty();
}

}  // namespace virep::contact
